from ._relsafe import (ConditionParams as ConditionParams, InputError as InputError, ParameterSet as ParameterSet,
                       RelativeEkf as RelativeEkf, SafetyFilter as SafetyFilter, Scenario as Scenario,
                       SingleIntegratorCertificate as SingleIntegratorCertificate, TagLayout as TagLayout, UnicycleCertificate as UnicycleCertificate,
                       __version__ as __version__, certificate_claim_ids as certificate_claim_ids, certify as certify, counterexample as counterexample, falsify as falsify,
                       families as families, halfplane as halfplane, load_parameter_set as load_parameter_set,
                       load_scenario as load_scenario, observability_map as observability_map,
                       parse_parameter_set as parse_parameter_set, parse_scenario as parse_scenario, ranges as ranges, replay as replay, simulate as simulate)
