#include "relsafe/proofcheck/proof_check.hpp"

#include <cctype>
#include <utility>
#include <vector>

#include "relsafe/certify/claim_symmetry.hpp"
#include "relsafe/certify/reduced_claims.hpp"
#include "relsafe/core/digest.hpp"
#include "relsafe/proofcheck/dyadic_interval.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/verify/claim_functions.hpp"

#include "exact_proofs.hpp"
#include "proof_parsing.hpp"

namespace relsafe::proofcheck {

using RI = DyadicInterval;
using Json = nlohmann::json;

namespace {

constexpr const char* kSchema = "relsafe.proof/1";  // certify/proof_export.hpp's kProofSchema

/// A proof that does not hold: the box at fault (when one is) and why.
struct Rejection {
  std::optional<long> box;
  std::string reason;
};

}  // namespace

const Json& member(const Json& j, const char* key, const std::string& source) {
  if (!j.is_object() || !j.contains(key)) throw InputError(source, key, "expected this key (a relsafe.proof/1 file)");
  return j.at(key);
}
std::string text(const Json& j, const char* key, const std::string& source) {
  const Json& v = member(j, key, source);
  if (!v.is_string()) throw InputError(source, key, "expected a string");
  return v.get<std::string>();
}

namespace {

/// floor(log2 |q|) for q ≠ 0.
long floor_log2(const mpq_class& q) {
  const mpz_class num = abs(q.get_num());
  const mpz_class& den = q.get_den();
  long e =
      static_cast<long>(mpz_sizeinbase(num.get_mpz_t(), 2)) - static_cast<long>(mpz_sizeinbase(den.get_mpz_t(), 2));
  // |q| ≥ 2^e ⇔ num ≥ den·2^e
  mpz_class lhs = num, rhs = den;
  if (e >= 0) rhs <<= static_cast<mp_bitcnt_t>(e);
  else lhs <<= static_cast<mp_bitcnt_t>(-e);
  return lhs >= rhs ? e : e - 1;
}

/// q rounded up to a dyadic rational m·2^k with |m| < 2^bits (exact when q is one): a double's rounding
/// upward when bits = 53 and q is in double's normal range.
mpq_class round_up_dyadic(const mpq_class& q, int bits) {
  if (sgn(q) == 0) return q;
  const long k = bits - 1 - floor_log2(q);  // |q|·2^k ∈ [2^(bits−1), 2^bits)
  mpz_class scaled_num = q.get_num(), scaled_den = q.get_den();
  if (k >= 0) scaled_num <<= static_cast<mp_bitcnt_t>(k);
  else scaled_den <<= static_cast<mp_bitcnt_t>(-k);
  mpz_class m;
  mpz_cdiv_q(m.get_mpz_t(), scaled_num.get_mpz_t(), scaled_den.get_mpz_t());
  return times_power_of_two(m, -k);
}

}  // namespace

/// "n", "-n" or "n/d" (d > 0), exactly.
mpq_class parse_rational(const std::string& s, const std::string& source, const char* key) {
  std::size_t i = s.empty() || s[0] != '-' ? 0 : 1;
  const std::size_t digits_from = i;
  while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i;
  bool ok = i > digits_from;
  if (ok && i < s.size()) {
    ok = s[i] == '/' && i + 1 < s.size();
    for (std::size_t k = i + 1; ok && k < s.size(); ++k) ok = std::isdigit(static_cast<unsigned char>(s[k])) != 0;
  }
  if (ok) {
    mpq_class q(s, 10);
    if (sgn(q.get_den()) != 0) {
      q.canonicalize();
      return q;
    }
  }
  throw InputError(source, key, "expected an exact rational \"n\" or \"n/d\" with d > 0, got '" + s + "'");
}

namespace {

/// A C99 hexadecimal floating-point literal ([-]0xH[.H]p[+-]D), exactly.
std::optional<mpq_class> parse_hex(const std::string& s) {
  std::size_t i = 0;
  const bool negative = !s.empty() && s[0] == '-';
  if (negative) i = 1;
  if (s.compare(i, 2, "0x") != 0) return std::nullopt;
  i += 2;
  mpz_class mantissa = 0;
  long fraction_digits = 0;
  bool any = false, point = false;
  for (; i < s.size() && s[i] != 'p'; ++i) {
    if (s[i] == '.' && !point) {
      point = true;
      continue;
    }
    const char c = static_cast<char>(std::tolower(static_cast<unsigned char>(s[i])));
    int digit = -1;
    if (c >= '0' && c <= '9') digit = c - '0';
    if (c >= 'a' && c <= 'f') digit = 10 + c - 'a';
    if (digit < 0) return std::nullopt;
    mantissa = mantissa * 16 + digit;
    any = true;
    if (point) ++fraction_digits;
  }
  if (!any || i >= s.size() || i + 1 >= s.size()) return std::nullopt;
  ++i;  // 'p'
  const bool exp_negative = s[i] == '-';
  if (s[i] == '-' || s[i] == '+') ++i;
  if (i >= s.size() || s.size() - i > 6) return std::nullopt;
  long exponent = 0;
  for (; i < s.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(s[i]))) return std::nullopt;
    exponent = exponent * 10 + (s[i] - '0');
  }
  if (exp_negative) exponent = -exponent;
  exponent -= 4 * fraction_digits;
  return times_power_of_two(negative ? mpz_class(-mantissa) : mantissa, exponent);
}

}  // namespace

mpq_class hex_value(const Json& j, const std::string& source, const char* key) {
  if (j.is_string())
    if (const auto q = parse_hex(j.get<std::string>())) return *q;
  throw InputError(source, key, "expected a hexadecimal floating-point literal such as \"0x1.8p-1\"");
}

/// The double equal to q, when q is one (the prover's numbers are).
std::optional<double> exact_double(const mpq_class& q) {
  const double d = q.get_d();
  if (!std::isfinite(d) || mpq_class(d) != q) return std::nullopt;
  return d;
}

std::string text_of(const mpq_class& q) { return q.get_str(); }

mpq_class rational_member(const Json& j, const char* key, const std::string& source) {
  const Json& v = member(j, key, source);
  if (!v.is_string()) throw InputError(source, key, "expected an exact rational as a string");
  return parse_rational(v.get<std::string>(), source, key);
}

FileConstants read_constants(const Json& proof, const std::string& source) {
  FileConstants f;
  const Json& c = member(proof, "constants", source);
  const Json& cond = member(c, "condition", source);
  auto q = [&](const Json& j, const char* key) { return rational_member(j, key, source); };
  f.k.condition = {q(cond, "R"), q(cond, "alpha"), q(cond, "w"),       q(cond, "gamma"), q(cond, "kb"), q(cond, "eta"),
                   q(cond, "M"), q(cond, "Mdot"),  q(cond, "gamma_h"), q(cond, "m1"),    q(cond, "m2")};
  f.k.error_radius = q(c, "error_radius");
  f.k.speed_bound = q(c, "speed_bound");
  f.k.rho_max = q(c, "rho_max");
  const auto hold = exact_double(q(c, "share_hold_time"));
  if (!hold) throw InputError(source, "share_hold_time", "expected a double's exact value");
  f.k.share_hold_time = *hold;
  const auto activation = exact_double(q(c, "activation_range"));
  if (!activation) throw InputError(source, "activation_range", "expected a double's exact value");
  f.k.activation_range = *activation;
  const Json& truth = member(c, "truth_in_safe_set", source);
  if (!truth.is_boolean()) throw InputError(source, "truth_in_safe_set", "expected true or false");
  f.options.truth_in_safe_set = truth.get<bool>();
  const Json& vb = member(c, "v_box", source);
  if (!vb.is_array() || vb.size() != 2 || !vb[0].is_array() || vb[0].size() != 2 || !vb[1].is_array() ||
      vb[1].size() != 2)
    throw InputError(source, "v_box", "expected [[lo_x, hi_x], [lo_y, hi_y]]");
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      const Json& e = vb[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
      if (!e.is_string()) throw InputError(source, "v_box", "expected exact rationals as strings");
      f.v_box[i][j] = parse_rational(e.get<std::string>(), source, "v_box");
      if (!exact_double(f.v_box[i][j])) throw InputError(source, "v_box", "expected doubles' exact values");
    }
  f.Ts = q(c, "Ts");
  return f;
}

namespace {

/// The claim as the file states it, in the checker's scalar.
struct Setup {
  std::string kind;
  verify::ClaimId id = verify::ClaimId::cor1_boundary;
  Family family = Family::cor1;
  verify::ClaimOptions options;
  verify::ClaimConstants<RI> k{};
  VelocityBox raw_box, dual_box;
  int n = 0;
  std::vector<mpq_class> lo, hi;  ///< the domain of the proof, rebuilt from the constants
  mpq_class required_margin;
  certify::ClaimSymmetry symmetry = certify::ClaimSymmetry::none;
  std::optional<std::string> rejection;  ///< a reduction the checker cannot verify
};

/// The file's `symmetry` (absent: none); an unknown name is a rejection.
std::optional<std::string> read_symmetry(Setup& s, const Json& proof, const std::string& source) {
  if (!proof.contains("symmetry")) return std::nullopt;
  const std::string name = text(proof, "symmetry", source);
  const auto symmetry = certify::symmetry_from_name(name);
  if (!symmetry) return "the symmetry '" + name + "' is not one the checker knows (none, axes, square, rotations)";
  s.symmetry = *symmetry;
  return std::nullopt;
}

/// The symmetry, verified from the claim and the constants before the domain is reduced to its fundamental
/// region (claim_symmetry.hpp): the claim must be on the list of claims invariant under orthogonal maps, and
/// the group must map the claim's box — rebuilt from the constants (for rotations with U_ad relaxed to
/// [−k_b, k_b]²) — onto itself. Returns why not, or nothing.
std::optional<std::string> reduce_by_symmetry(Setup& s, const std::string& claim, const mpq_class (&v_box)[2][2],
                                              const verify::ClaimBox<RI>& d) {
  if (s.symmetry == certify::ClaimSymmetry::none) return std::nullopt;
  const std::string name(certify::symmetry_name(s.symmetry));
  if (!certify::orthogonally_invariant(s.id))
    return "the symmetry '" + name + "' is claimed for " + claim +
           ", which is not on the checker's list of claims invariant under orthogonal maps";
  const bool square = s.symmetry == certify::ClaimSymmetry::square;
  if (!certify::box_invariant(s.symmetry, v_box[0][0], v_box[0][1], v_box[1][0], v_box[1][1]))
    return "the symmetry '" + name + "' needs U_ad " +
           (square ? "a square symmetric under diag(+-1, +-1) and the swap x <-> y"
                   : "symmetric under diag(+-1, +-1)") +
           ", but v_box is [" + text_of(v_box[0][0]) + ", " + text_of(v_box[0][1]) + "] x [" + text_of(v_box[1][0]) +
           ", " + text_of(v_box[1][1]) + "]";
  auto at = [&](int i, bool upper) { return (upper ? d.hi : d.lo)[static_cast<std::size_t>(i)].lo().to_mpq(); };
  for (int i = 0; i < d.n; ++i) {  // positions, errors, velocities: each [−c, c] (and, for square, pairs alike)
    if (at(i, false) != -at(i, true) || (square && i % 2 == 1 && at(i, true) != at(i - 1, true)))
      return "the symmetry '" + name + "' needs the claim's box mapped onto itself, but coordinate " +
             std::to_string(i) + " is [" + text_of(at(i, false)) + ", " + text_of(at(i, true)) + "]";
  }
  certify::reduce_domain<mpq_class>(s.symmetry, s.lo, s.hi);
  return std::nullopt;
}

template <class T>
verify::ClaimValues<T> evaluate(const Setup& s, const verify::ClaimConstants<T>& k, double lambda, const T* x) {
  if (s.kind == "box" || s.kind == "duality") {
    verify::ClaimValues<T> v = s.kind == "box" ? verify::evaluate_claim(s.id, k, s.options, x)
                                               : certify::dual_claim(s.id, s.options, k, s.dual_box, lambda, x);
    certify::add_symmetry_hypothesis(v, s.symmetry, x);  // the wedge of `square`, verified by reduce_by_symmetry
    return v;
  }
  return certify::feasibility_claim(s.family, k.condition, s.raw_box, k.rho_max, T(T(2) * k.condition.R), true, x);
}

/// lhs − rhs of the hypothesis `h`, or of the conclusion (h < 0).
template <class T>
T difference(const verify::ClaimValues<T>& v, int h) {
  const verify::Sides<T>& sides = h < 0 ? v.conclusion : v.hypotheses[static_cast<std::size_t>(h)];
  return sides.lhs - sides.rhs;
}

/// The prover's midpoint lo + 0.5 (hi − lo), evaluated as it does in doubles rounded upward (certify's
/// mean-value form), exactly reproduced in rationals: each result rounded up to 53 significant bits.
mpq_class prover_midpoint(const mpq_class& lo, const mpq_class& hi) {
  const mpq_class width = round_up_dyadic(mpq_class(hi - lo), 53);
  return round_up_dyadic(mpq_class(lo + width / 2), 53);
}

Setup setup_of(const Json& proof, const std::string& claim, const std::string& source) {
  Setup s;
  s.kind = text(proof, "method", source);
  const FileConstants file = read_constants(proof, source);
  s.k = file.k.cast<RI>();
  s.options = file.options;
  const mpq_class(&box)[2][2] = file.v_box;
  s.raw_box.lo = Vec2(box[0][0].get_d(), box[1][0].get_d());
  s.raw_box.hi = Vec2(box[0][1].get_d(), box[1][1].get_d());
  const RI Ts(file.Ts);
  s.required_margin = parse_rational(text(proof, "required_margin", source), source, "required_margin");

  // The domain the leaves must partition, from the constants (verify::claim_domain, the claims' one definition);
  // a reduction that relaxes U_ad evaluates the claim with [−k_b, k_b]² in its place.
  s.rejection = read_symmetry(s, proof, source);
  const bool relaxed = certify::relaxes_input_box(s.symmetry);
  const RI& kb = s.k.speed_bound;
  const Vec2T<RI> v_lo = relaxed ? Vec2T<RI>{-kb, -kb} : Vec2T<RI>{RI(box[0][0]), RI(box[1][0])};
  const Vec2T<RI> v_hi = relaxed ? Vec2T<RI>{kb, kb} : Vec2T<RI>{RI(box[0][1]), RI(box[1][1])};
  if (relaxed && !exact_double(kb.lo().to_mpq()))
    throw InputError(source, "speed_bound", "expected a double's exact value");
  if (s.kind == "box" || s.kind == "duality") {
    const auto id = verify::claim_from_name(claim);
    if (!id || verify::claim_dimension(*id) == 0)
      throw InputError(source, "claim", "expected a pointwise claim id, got '" + claim + "'");
    s.id = *id;
    const verify::ClaimForm form = verify::claim_form(s.id);
    if (s.kind == "duality" && form != verify::ClaimForm::boundary && form != verify::ClaimForm::everywhere)
      throw InputError(source, "method", "the duality step applies to <family>.boundary and <family>.everywhere only");
    const verify::ClaimBox<RI> d = verify::claim_domain(s.id, s.k, v_lo, v_hi, Ts);
    s.n = s.kind == "duality" ? d.n - 2 : d.n;
    for (int i = 0; i < s.n; ++i) {
      s.lo.push_back(d.lo[static_cast<std::size_t>(i)].lo().to_mpq());
      s.hi.push_back(d.hi[static_cast<std::size_t>(i)].lo().to_mpq());
    }
    if (s.kind == "duality") {  // v ranges over the claim's last two coordinates: U_ad ∩ [−k_b, k_b]²
      const auto at = [&](int i, bool upper) {
        const RI& e = upper ? d.hi[static_cast<std::size_t>(i)] : d.lo[static_cast<std::size_t>(i)];
        return exact_double(e.lo().to_mpq()).value_or(0.0);
      };
      s.dual_box.lo = Vec2(at(d.n - 2, false), at(d.n - 1, false));
      s.dual_box.hi = Vec2(at(d.n - 2, true), at(d.n - 1, true));
    }
    if (!s.rejection) s.rejection = reduce_by_symmetry(s, claim, box, d);
  } else if (s.kind == "qp-feasible") {
    if (!s.rejection && s.symmetry != certify::ClaimSymmetry::none)
      s.rejection = "a symmetry is claimed for a qp-feasible proof, which the checker never reduces";
    const std::string prefix = "qp.feasible.";
    const auto f = claim.rfind(prefix, 0) == 0 ? family_from_name(claim.substr(prefix.size())) : std::nullopt;
    if (!f)
      throw InputError(source, "claim",
                       "expected qp.feasible.<family> for the method qp-feasible, got '" + claim + "'");
    s.family = *f;
    s.n = 2;
    s.lo.assign(2, mpq_class(-s.k.rho_max.lo().to_mpq()));
    s.hi.assign(2, s.k.rho_max.lo().to_mpq());
  } else {
    throw InputError(source, "method", "expected box, duality or qp-feasible, got '" + s.kind + "'");
  }
  return s;
}

/// The leaf's enclosure of the quantity that discharged it, in its form: natural, or natural ∩ mean-value
/// (the natural enclosure alone where the gradient is unbounded on the box).
RI enclosure(const Setup& s, const std::vector<mpq_class>& lo, const std::vector<mpq_class>& hi, int h, bool mean_value,
             double lambda, bool& by_construction, int& hypotheses) {
  std::array<RI, DyadicDual::kDim> x;
  for (int i = 0; i < s.n; ++i)
    x[static_cast<std::size_t>(i)] = RI(lo[static_cast<std::size_t>(i)], hi[static_cast<std::size_t>(i)]);
  if (!mean_value) {
    const verify::ClaimValues<RI> natural = evaluate(s, s.k, lambda, x.data());
    hypotheses = natural.num_hypotheses;
    if (h >= natural.num_hypotheses) return RI();
    by_construction = h >= 0 && natural.hypotheses[static_cast<std::size_t>(h)].by_construction;
    return difference(natural, h);
  }
  // One evaluation in forward-mode derivatives gives both the natural enclosure (its values: the same
  // operations on the same intervals) and the gradient on the box.
  std::array<DyadicDual, DyadicDual::kDim> xd;
  for (int i = 0; i < s.n; ++i)
    xd[static_cast<std::size_t>(i)] = DyadicDual::variable(x[static_cast<std::size_t>(i)], i, s.n);
  const verify::ClaimValues<DyadicDual> grad = evaluate(s, s.k.cast<DyadicDual>(), lambda, xd.data());
  hypotheses = grad.num_hypotheses;
  if (h >= grad.num_hypotheses) return RI();
  by_construction = h >= 0 && grad.hypotheses[static_cast<std::size_t>(h)].by_construction;
  const verify::Sides<DyadicDual>& g = h < 0 ? grad.conclusion : grad.hypotheses[static_cast<std::size_t>(h)];
  const RI value = g.lhs.v - g.rhs.v;
  if (g.lhs.unbounded || g.rhs.unbounded) return value;
  // Mean-value form at the prover's midpoint m: f(m) + Σ_j ∇_j f(X) (X_j − m_j).
  std::array<RI, DyadicDual::kDim> mid;
  for (int i = 0; i < s.n; ++i)
    mid[static_cast<std::size_t>(i)] =
        RI(prover_midpoint(lo[static_cast<std::size_t>(i)], hi[static_cast<std::size_t>(i)]));
  const verify::ClaimValues<RI> at_mid = evaluate(s, s.k, lambda, mid.data());
  RI centred = difference(at_mid, h);
  for (int j = 0; j < s.n; ++j) {
    const auto u = static_cast<std::size_t>(j);
    const RI zero;
    const RI& gl = j < g.lhs.n ? g.lhs.d[u] : zero;
    const RI& gr = j < g.rhs.n ? g.rhs.d[u] : zero;
    centred += (gl - gr) * (x[u] - mid[u]);
  }
  return intersect(value, centred);
}

/// Checks one leaf; returns why it fails, or nothing. `max_bound` collects the conclusion's bounds.
std::optional<std::string> check_leaf(const Setup& s, const std::vector<mpq_class>& lo,
                                      const std::vector<mpq_class>& hi, const Json& leaf, const std::string& source,
                                      std::optional<mpq_class>& max_bound) {
  const std::string by = text(leaf, "discharged_by", source);
  const std::string form = text(leaf, "form", source);
  if (form != "natural" && form != "mean-value")
    throw InputError(source, "form", "expected natural or mean-value, got '" + form + "'");
  int h = -1;
  if (by == "hypothesis") {
    const Json& hj = member(leaf, "hypothesis", source);
    if (!hj.is_number_integer()) throw InputError(source, "hypothesis", "expected a hypothesis index");
    h = hj.get<int>();
    if (h < 0) return "hypothesis index " + std::to_string(h) + " does not exist";
  } else if (by != "conclusion") {
    throw InputError(source, "discharged_by", "expected hypothesis or conclusion, got '" + by + "'");
  }
  const mpq_class bound = hex_value(member(leaf, "bound", source), source, "bound");
  double lambda = 0.0;
  if (s.kind == "duality") {
    const auto l = exact_double(hex_value(member(leaf, "lambda", source), source, "lambda"));
    if (!l || !(*l >= 0.0)) return std::string("the duality step's lambda is not a number >= 0");
    lambda = *l;
  } else if (leaf.contains("lambda")) {
    return std::string("a lambda is recorded but the method has no duality step");
  }
  bool by_construction = false;
  int hypotheses = 0;
  RI e;
  try {
    e = enclosure(s, lo, hi, h, form == "mean-value", lambda, by_construction, hypotheses);
  } catch (const UndecidedComparison& ex) {
    return std::string(ex.what());
  } catch (const std::domain_error& ex) {
    return std::string(ex.what());
  }
  if (h >= hypotheses) return "hypothesis index " + std::to_string(h) + " does not exist";
  if (h >= 0) {
    if (by_construction) return "hypothesis " + std::to_string(h) + " holds by construction and cannot fail";
    if (!(sgn(bound) > 0)) return "the recorded bound of hypothesis " + std::to_string(h) + "'s slack is not > 0";
    if (const mpq_class slack = e.lo().to_mpq(); slack < bound)
      return "hypothesis " + std::to_string(h) +
             " is not certainly violated with the recorded bound: its slack's lower bound is " + text_of(slack) + " (" +
             std::to_string(slack.get_d()) + "), recorded " + text_of(bound);
    return std::nullopt;
  }
  if (bound > -s.required_margin)
    return "the recorded bound " + text_of(bound) + " of the violation does not meet the required margin " +
           text_of(s.required_margin);
  if (const mpq_class violation = e.hi().to_mpq(); violation > bound)
    return "the conclusion's violation is not certainly <= the recorded bound: its upper bound is " +
           text_of(violation) + " (" + std::to_string(violation.get_d()) + "), recorded " + text_of(bound) + " (" +
           std::to_string(bound.get_d()) + ")";
  if (!max_bound || bound > *max_bound) max_bound = bound;
  return std::nullopt;
}

std::optional<Rejection> check_tree(const Setup& s, const Json& proof, const std::string& source, long& leaves,
                                    std::optional<mpq_class>& max_bound) {
  // The recorded domain must be the claim's.
  const Json& domain = member(proof, "domain", source);
  if (!domain.is_array() || static_cast<int>(domain.size()) != s.n)
    return Rejection{{},
                     "the domain has " + std::to_string(domain.is_array() ? domain.size() : 0) +
                         " coordinates, the claim " + std::to_string(s.n)};
  for (int i = 0; i < s.n; ++i) {
    const Json& d = domain[static_cast<std::size_t>(i)];
    if (!d.is_array() || d.size() != 2 || !d[0].is_string() || !d[1].is_string())
      throw InputError(source, "domain", "expected [lo, hi] pairs of exact rationals");
    if (parse_rational(d[0].get<std::string>(), source, "domain") != s.lo[static_cast<std::size_t>(i)] ||
        parse_rational(d[1].get<std::string>(), source, "domain") != s.hi[static_cast<std::size_t>(i)])
      return Rejection{{},
                       "domain coordinate " + std::to_string(i) + " is not the claim's [" +
                           text_of(s.lo[static_cast<std::size_t>(i)]) + ", " +
                           text_of(s.hi[static_cast<std::size_t>(i)]) + "]"};
  }
  const Json& tree = member(proof, "tree", source);
  const Json& boxes = member(proof, "boxes", source);
  if (!tree.is_array() || !boxes.is_array()) throw InputError(source, "tree", "expected the arrays tree and boxes");
  struct Item {
    std::vector<mpq_class> lo, hi;
  };
  std::vector<Item> stack{{s.lo, s.hi}};
  std::size_t t = 0;
  long next = 0;
  while (!stack.empty()) {
    if (t >= tree.size())
      return Rejection{next,
                       "the split tree ends before it covers the domain (box " + std::to_string(next) + " and on)"};
    Item box = std::move(stack.back());
    stack.pop_back();
    const Json& token = tree[t++];
    if (token.is_number_integer()) {
      const long k = token.get<long>();
      if (k != next)
        return Rejection{
            next, "the split tree names box " + std::to_string(k) + " where box " + std::to_string(next) + " is due"};
      if (k >= static_cast<long>(boxes.size())) return Rejection{k, "missing from the boxes array"};
      const Json& leaf = boxes[static_cast<std::size_t>(k)];
      const Json& blo = member(leaf, "lo", source);
      const Json& bhi = member(leaf, "hi", source);
      if (!blo.is_array() || !bhi.is_array() || static_cast<int>(blo.size()) != s.n ||
          static_cast<int>(bhi.size()) != s.n)
        return Rejection{k, "its bounds do not have " + std::to_string(s.n) + " coordinates"};
      for (int i = 0; i < s.n; ++i) {
        const auto u = static_cast<std::size_t>(i);
        if (hex_value(blo[u], source, "lo") != box.lo[u] || hex_value(bhi[u], source, "hi") != box.hi[u])
          return Rejection{k, "its bounds on coordinate " + std::to_string(i) + " differ from the split tree's [" +
                                  text_of(box.lo[u]) + ", " + text_of(box.hi[u]) + "]"};
      }
      if (const auto why = check_leaf(s, box.lo, box.hi, leaf, source, max_bound)) return Rejection{k, *why};
      ++next;
      continue;
    }
    if (!token.is_array() || token.size() != 2 || !token[0].is_number_integer())
      throw InputError(source, "tree", "expected a box index or [coordinate, split point]");
    const int c = token[0].get<int>();
    if (c < 0 || c >= s.n)
      return Rejection{next, "a split before box " + std::to_string(next) + " names coordinate " + std::to_string(c)};
    const mpq_class at = hex_value(token[1], source, "tree");
    const auto u = static_cast<std::size_t>(c);
    if (!(box.lo[u] < at && at < box.hi[u]))
      return Rejection{next, "the split before box " + std::to_string(next) + " at " + text_of(at) + " on coordinate " +
                                 std::to_string(c) + " is not strictly inside its box [" + text_of(box.lo[u]) + ", " +
                                 text_of(box.hi[u]) + "]"};
    Item low = box, high = std::move(box);
    low.hi[u] = at;
    high.lo[u] = at;
    stack.push_back(std::move(high));
    stack.push_back(std::move(low));
  }
  if (t != tree.size()) return Rejection{{}, "the split tree has entries beyond the domain's partition"};
  if (next != static_cast<long>(boxes.size())) return Rejection{next, "not a leaf of the split tree"};
  leaves = next;
  return std::nullopt;
}

}  // namespace

ProofDirectory::ProofDirectory(Reader read, std::string source_prefix)
    : read_(std::move(read)), prefix_(std::move(source_prefix)) {}

ProofDirectory::File ProofDirectory::file(const std::string& name) {
  if (const auto known = files_.find(name); known != files_.end()) return known->second;
  File f;
  f.check.claim = name;
  std::optional<std::string> bytes = read_(name);
  if (bytes) {
    f.found = true;
    f.bytes = bytes->size();
    f.fnv1a64 = fnv1a64_hex(*bytes);     // the digest certify named the sibling with
    if (in_progress_.count(name) > 0) {  // reached again through its own lemmas: rejected here, not recorded
      f.check.reason = "names itself through its sibling lemmas";
      return f;
    }
    const std::string source = prefix_ + name;
    const Json proof = Json::parse(*bytes, nullptr, false);
    bytes.reset();  // only the parsed file is held while it is checked
    if (proof.is_discarded())
      throw InputError(source, "", "expected JSON (a proof file written by relsafe certify --proof)");
    in_progress_.insert(name);
    try {
      f.check = check_proof(proof, source, this);
    } catch (...) {
      in_progress_.erase(name);
      throw;
    }
    in_progress_.erase(name);
    for (const char* key : {"claim", "constants"})
      if (proof.contains(key)) f.head[key] = proof[key];
  }
  return files_.emplace(name, std::move(f)).first->second;
}

ProofCheck check_proof(const nlohmann::json& proof, const std::string& source, ProofDirectory* directory) {
  ProofCheck out;
  if (!proof.is_object() || !proof.contains("schema") || proof["schema"] != kSchema)
    throw InputError(source, "schema", std::string("expected a proof file (schema ") + kSchema + ")");
  out.claim = text(proof, "claim", source);
  const Json& checkable = member(proof, "checkable", source);
  if (!checkable.is_boolean()) throw InputError(source, "checkable", "expected true or false");
  out.method = text(proof, "method", source);
  if (!checkable.get<bool>()) {
    out.verdict = ProofVerdict::not_checkable;
    out.reason = proof.contains("reason") && proof["reason"].is_string() ? proof["reason"].get<std::string>() : "";
    return out;
  }
  if (auto exact = check_exact_proof(proof, out, source, directory)) return *exact;
  const Setup s = setup_of(proof, out.claim, source);
  if (s.rejection) {
    out.reason = *s.rejection;
    return out;
  }
  out.symmetry_group = std::string(certify::symmetry_name(s.symmetry));
  out.symmetry = std::string(certify::symmetry_region_text(s.symmetry));
  std::optional<mpq_class> max_bound;
  if (const auto r = check_tree(s, proof, source, out.boxes, max_bound)) {
    out.box = r->box;
    out.reason = r->reason;
    return out;
  }
  const Json& margin = member(proof, "margin", source);
  if (max_bound) {
    const mpq_class established = -*max_bound;
    if (!margin.is_null() &&
        parse_rational(margin.is_string() ? margin.get<std::string>() : "", source, "margin") > established) {
      out.reason = "the recorded margin exceeds the margin the boxes establish, " + text_of(established);
      return out;
    }
    out.margin = text_of(established);
  } else if (!margin.is_null()) {
    out.reason = "a margin is recorded but no box was discharged by the conclusion";
    return out;
  }
  out.verdict = ProofVerdict::valid;
  return out;
}

}  // namespace relsafe::proofcheck
