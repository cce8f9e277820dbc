"""relsafe: decentralized control-barrier-function safety filters for robots that know each other only
through a relative-state estimate (an EKF on UWB ranges), with the simulator and the verification toolkit.

Every function is a thin binding over the C++ libraries (docs/python.md): the same loaders and validation,
the same filter, the same campaigns and certificates as the ``relsafe`` command line.

Bad input raises :class:`InputError` (a :class:`ValueError`) whose message names the file (or argument), the
key and what was expected, as the command line prints it.
"""
from ._relsafe import (  # noqa: F401  (the public API)
    ConditionParams,
    InputError,
    ParameterSet,
    RelativeEkf,
    SafetyFilter,
    Scenario,
    SingleIntegratorCertificate,
    TagLayout,
    UnicycleCertificate,
    __version__,
    certificate_claim_ids,
    certify,
    counterexample,
    falsify,
    families,
    halfplane,
    load_parameter_set,
    load_scenario,
    observability_map,
    parse_parameter_set,
    parse_scenario,
    ranges,
    replay,
    simulate,
)


def _filter_from_parameter_set(cls, family, params, robot=0, **options):
    """The filter of robot ``robot`` (0 or 1) of a parameter set: its own share and error bound, and U_ad."""
    return cls(family, params.condition_params(robot), v_box=params.v_box, **options)


SafetyFilter.from_parameter_set = classmethod(_filter_from_parameter_set)

__all__ = [
    "ConditionParams", "InputError", "ParameterSet", "RelativeEkf", "SafetyFilter", "Scenario",
    "SingleIntegratorCertificate", "TagLayout", "UnicycleCertificate", "__version__", "certificate_claim_ids", "certify", "counterexample", "falsify", "families",
    "halfplane", "load_parameter_set", "load_scenario", "observability_map", "parse_parameter_set", "parse_scenario", "ranges", "replay",
    "simulate",
]
