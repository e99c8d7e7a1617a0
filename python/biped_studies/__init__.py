"""biped-studies: parameter studies and a Gymnasium environment over the BipedWalker FMU.

Importable API (the CLI ``biped-studies`` is a thin layer over it)::

    from biped_studies import build_study, load_study_file, run_study, find_fmu
    study = build_study("tolerance", grid={"kp": [2.5, 3.0], "kd": [0.3], "height": [0.012, 0.016]})
    report = run_study(study, "out/tol", find_fmu(), n_workers=2)   # dask LocalCluster
    report.frame                                                     # pandas, one row per run

The Gymnasium environments ``BipedStepDown-v0`` / ``BipedStepDownContinuous-v0`` (one step per
walking step, vectorised with ``vectorization_mode="vector_entry_point"``) are registered by
``import biped_studies``; ``gymnasium.make("biped_studies:BipedStepDown-v0")`` imports it.
"""

from . import gym_env  # noqa: F401  (registers the Gymnasium environments)
from .execute import StudyReport, bench, dask_client, run_in_process, run_study, ship_fmu
from .fmu import FmuError, FmuModel, Walker, default_fmu_path, find_fmu, load_model
from .protocols import PAPER_HEIGHTS, PROTOCOL_KEYS, PROTOCOLS
from .runner import FmuRef, execute_run
from .study import RunSpec, Store, Study, build_study, load_study_file, make_run_id

__version__ = "0.1.0"

__all__ = [
    "PAPER_HEIGHTS",
    "PROTOCOLS",
    "PROTOCOL_KEYS",
    "FmuError",
    "FmuModel",
    "FmuRef",
    "RunSpec",
    "Store",
    "Study",
    "StudyReport",
    "Walker",
    "bench",
    "build_study",
    "dask_client",
    "default_fmu_path",
    "execute_run",
    "find_fmu",
    "load_model",
    "load_study_file",
    "make_run_id",
    "run_in_process",
    "run_study",
    "ship_fmu",
]
