#pragma once
/// @file params.hpp
/// A parameter set: the constants of the safety conditions, the admissible inputs, the analysis
/// domain and the sensor layout (keys, ranges and defaults in parameter_schema.hpp, rendered in
/// docs/parameters.md). Loading validates everything and throws InputError naming the file, the key
/// and what was expected.
#include <array>
#include <string>
#include <vector>

#include "relsafe/core/conditions.hpp"
#include "relsafe/core/controllers.hpp"
#include "relsafe/core/random.hpp"
#include "relsafe/core/range_model.hpp"

namespace relsafe {

struct ParameterSet {
  std::string name;
  std::string description;
  std::string source;  ///< file it came from (for messages and reports)
  // safety
  double R = 0.5;
  double alpha = 0.5;
  std::array<double, 2> w{0.5, 0.5};
  std::array<std::string, 2> w_text{"0.5", "0.5"};  ///< the shares as written in the file (exact decimals)
  std::array<double, 2> gamma{0.3, 0.3};
  double kb = 0.7072;
  double eta = 0.5;
  double iss_M = 0.1;
  double iss_Mdot = 0.0;
  double m1 = 0.125;
  double m2 = 0.02;
  double gamma_h = 16.0;  ///< Lipschitz constant of h on the domain; default 2·rho_max (tightest linear one)
  double Ts = 0.25;  ///< sample period: inputs are held over [t, t + T_s] (the `<family>.sampled` claims; §4.4: 0.25 s)
  double activation_range =
      2.0;  ///< m: the filters act below this smallest measured range (§4.4; the activation.range claim)
  // inputs
  InputLimits limits{};
  // domain
  double rho_max = 8.0;
  // sensors
  TagMatrix tags1;
  TagMatrix tags2;
  NoiseModel range_noise = NoiseModel::uniform(0.5);

  /// Robot i's (0 or 1) condition constants: its own w_i and γ_i.
  ConditionParams<double> condition_params(int robot) const;
  /// Robot i's view of the tags (own tags first).
  TagLayout layout_for(int robot) const;
};

/// Checks of a parameter set that an analysis may want to report as a verdict instead of rejecting
/// the file (the certify layer decides `assumption.weights` itself).
struct ParameterSetChecks {
  bool weights_sum_to_one = true;  ///< reject w_1 + w_2 != 1 (tolerance 1e-9)
};

/// Loads and validates a parameter-set file. Throws InputError.
ParameterSet load_parameter_set(const std::string& path, const std::vector<std::string>& overrides = {},
                                const ParameterSetChecks& checks = {});
/// Parses parameter-set text; `source` names it in messages. Throws InputError.
ParameterSet parse_parameter_set(const std::string& yaml_text, const std::string& source);

}  // namespace relsafe
