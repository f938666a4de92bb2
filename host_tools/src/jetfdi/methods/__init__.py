"""The diagnosis methods, one package each (DESIGN.md "Diagnosis methods").

A method's package holds every host layer of it, side by side:

- ``part.py``: its part of the bundle, each type's writer (``to_json``),
  reader (``from_json``) and JSON Schema (``json_schema``) together;
- ``spec.py``: its steps of the detector specification (what libfdi's
  ``libfdi/src/fdi_<method>.c`` does, step for step);
- ``train.py``: its trainer;

and whatever else only it uses. Each layer registers the method once, by
the name the bundle records: ``jetfdi.bundle.DETECTION``/``ISOLATION``
(parts), ``jetfdi.detector.DETECTION_SPECS``/``ISOLATION_SPECS`` (specs) and
``jetfdi.training.DETECTION_TRAINERS``/``ISOLATION_TRAINERS`` (trainers).
Shared code names no method; nothing here imports this package's modules
(so importing a method's part never runs another method's code).
"""
