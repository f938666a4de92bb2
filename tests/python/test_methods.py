"""The method seam: a phase's detection and isolation methods are chosen by
the names the bundle records, and every layer (bundle types, the detector
specification, training, codegen) implements the same names. A method added
to one layer and not the others fails here, not in a user's firmware."""

from __future__ import annotations

import numpy as np
import pytest
from jetfdi import bundle, detector, training
from jetfdi.bundle import PhaseDetection, PhaseIsolation

# Every method that exists, by kind; the first is each kind's default.
DETECTION = ("egt_models", "residual_vector")
ISOLATION = ("fault_tree", "signatures")
# Host-side methods that codegen and libfdi do not carry yet (issue 15):
# codegen refuses them in one line. Empty once every method flies.
NOT_ONBOARD_YET: tuple[str, ...] = ()


def test_every_layer_implements_the_same_detection_methods() -> None:
    assert tuple(bundle.DETECTION) == DETECTION
    assert tuple(detector.DETECTION_SPECS) == DETECTION
    assert tuple(training.DETECTION_TRAINERS) == DETECTION
    # the default is the method that measures better (issue 15), not the first
    assert training.TrainRequest().detection_method == "residual_vector" in DETECTION


def test_every_layer_implements_the_same_isolation_methods() -> None:
    assert tuple(bundle.ISOLATION) == ISOLATION
    assert tuple(detector.ISOLATION_SPECS) == ISOLATION
    assert tuple(training.ISOLATION_TRAINERS) == ISOLATION
    # the default follows the detector: signatures on residual_vector's residuals
    req = training.TrainRequest()
    assert req.isolation_method == "auto" and req.isolation_method_used() == "signatures"
    egt = training.TrainRequest(detection_method="egt_models")
    assert egt.isolation_method_used() == "fault_tree"


def test_codegen_emits_every_method() -> None:
    emit = pytest.importorskip("jetfdi_codegen.emit")
    assert tuple(emit.DETECTION) == tuple(m for m in DETECTION if m not in NOT_ONBOARD_YET)
    assert tuple(emit.ISOLATION) == tuple(m for m in ISOLATION if m not in NOT_ONBOARD_YET)


def test_a_bundle_part_knows_its_method() -> None:
    assert bundle.DETECTION["egt_models"] is PhaseDetection
    assert bundle.ISOLATION["fault_tree"] is PhaseIsolation
    assert PhaseDetection.METHOD == "egt_models" and PhaseIsolation.METHOD == "fault_tree"


def test_training_refuses_an_unknown_method() -> None:
    from jetfdi.snapshots import SnapshotTable

    empty = SnapshotTable({}, np.array([]), np.array([]), ())
    req = training.TrainRequest(detection_method="crystal_ball")
    with pytest.raises(ValueError, match="--detection-method 'crystal_ball': one of egt_models"):
        training.train_bundle(empty, [], req)
