"""jetfdi host tools: simulator binding, model training, code generation."""

__version__ = "0.1.0"
