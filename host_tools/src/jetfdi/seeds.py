"""Every random stream jetfdi draws, in one table, with its purpose.

A stream is the user's ``--seed`` plus a fixed offset (or, for simulated
flights, a ``numpy.random.SeedSequence`` of the seed and a fixed stream
number), so that no two purposes ever share draws and the same seed gives
the same bundle byte for byte. The values are part of what a seed means:
changing one changes every bundle and figure made with that seed.
"""

from __future__ import annotations

from jetfdi.snapshots import FAULTS, PHASES

# ---- offsets added to --seed (libengine's generators take one integer) ----------
ISOLATION_HEALTHY_SET = 101  # fault_tree: the simulated healthy set (+ phase index)
ISOLATION_SETS = 202  # fault_tree: the simulated training sets (+ phase index)
RETUNE_HEALTHY_SETS = 303  # retune of fault_tree: healthy sets for the thresholds
RETUNE_RESPONSES = 404  # retune of fault_tree: fault responses for the thresholds
SIGNATURE_SETS = 505  # signatures: the simulated training sets (+ phase index)
SIGNATURE_RECALIBRATION = 606  # retune of signatures: fresh sets (+ phase index)
PER_FAULT = 1000  # isolation sets: + PER_FAULT x the fault's index (+ severity index)
PER_INDEX_NODE = 7919  # fault_tree: + PER_INDEX_NODE x the node (a prime: no overlap)
PER_NODE_RETRY = 104729  # fault_tree: a refused node's fresh GP run, x the retry
PER_PROTOCOL = 100_000  # isolation evaluation: + PER_PROTOCOL x (protocol index + 1)

# ---- stream numbers of simulated flights: SeedSequence(seed, STREAM, ...) ------------
STUDY_VALIDATION_SETS = 1  # evaluate --simulate: the modelling-error validation sets
STUDY_HEALTHY = 2  # evaluate --simulate: healthy sequences (false alarms)
STUDY_FAULTY = 3  # evaluate --simulate: faulty sequences (detection)
ORACLE_FLIGHTS = 9  # the all-sensor oracle's healthy flights
EGT_CALIBRATION_FLIGHTS = 77  # egt_models --calibration simulator: healthy residuals
RV_CALIBRATION_FLIGHTS = 78  # residual_vector --calibration simulator: statistics
RV_RETUNE_FLIGHTS = 79  # retune of residual_vector --calibration simulator
SCAN_BOOTSTRAP = 80  # the scan statistic's threshold: healthy sequences resampled
SCAN_CHECK = 81  # ... and a second, independent set that measures its rate
SCAN_MODEL = 82  # ... and sequences of the fitted heavy-tailed noise model (its tail)
SIGNATURE_FOLDS = 83  # signatures: operating points dealt into cross-validation folds
MATCHED_BOOTSTRAP = 84  # the matched test's threshold: healthy sequences resampled
MATCHED_CHECK = 85  # ... a second set that measures its rate
MATCHED_MODEL = 86  # ... and the fitted noise model's sequences

# Not a table entry: each GP run of egt_models draws from SeedSequence(seed,
# job, restart) (``jetfdi.methods.egt_models.train``), one stream per run.


def isolation_sets(seed: int, phase: str) -> int:
    """The seed the simulated isolation training sets of ``phase`` are drawn
    with (the bundle records it, so the baselines train on the same sets)."""
    return seed + ISOLATION_HEALTHY_SET + FAULTS.index("none") + PHASES.index(phase)
