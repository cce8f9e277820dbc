#pragma once
/// @file certificate.hpp
/// The certificate of a parameter set: for every claim of DESIGN.md (every robot whose constants
/// differ), a verdict a reviewer can trust —
///   proved     the interval prover discharged the whole domain (or, for thm6.markov, the thesis's
///              analytic proof applies; the entry says so), with a certified margin;
///   falsified  a witness that passed the exact re-check (from the falsifier or from a box the
///              prover found violating);
///   unknown    the budget ran out first; `coverage` says how much of the domain was decided —
/// plus the assumption checks and the QP-feasibility regions. JSON schema: docs/certify.md.
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "relsafe/certify/activation_room.hpp"
#include "relsafe/certify/assumptions.hpp"
#include "relsafe/certify/attained_margin.hpp"
#include "relsafe/certify/claim_symmetry.hpp"
#include "relsafe/certify/exact_multipliers.hpp"
#include "relsafe/certify/feasibility.hpp"
#include "relsafe/certify/joint_feasibility.hpp"
#include "relsafe/certify/markov_margin.hpp"
#include "relsafe/certify/prover.hpp"
#include "relsafe/sim/params.hpp"

namespace relsafe::certify {

inline constexpr const char* kCertificateSchema = "relsafe.certificate/1";

/// Every claim id the certificate decides: verify's claims, then assumption.kb_ball,
/// assumption.weights and qp.feasible.<family>.
std::vector<std::string> certificate_claim_ids();
/// Claim ids decided only when --claims names them: qp.joint.<family> (joint_feasibility.hpp).
std::vector<std::string> selectable_claim_ids();

struct CertifyOptions {
  std::vector<std::string> claims;  ///< ids to decide; empty = all
  double budget_seconds = 1200.0;   ///< wall-clock safety net of the whole certificate, shared equally by the claims
  long max_boxes = 4'000'000;       ///< prover boxes per pass of a claim (the deterministic budget; docs/certify.md)
  long falsifier_budget = 20000;    ///< claim evaluations of the witness search per claim
  std::uint64_t seed = 1;           ///< seeds the witness search (verify::claim_seed per claim)
  int threads = 0;                  ///< claims decided in parallel (0: all cores); verdicts do not depend on it
  int joint_k_max = 8;              ///< qp.joint.*: largest number of neighbours
  std::optional<double> joint_distance;  ///< qp.joint.*: neighbours at distance >= d (default 2R)
  /// Per-pair shares: each claim that depends on the robot's share w is decided once per distinct w
  /// here (the pair's other robot then has 1 − w); empty = the parameter set's safety.w.
  std::vector<double> shares;
  std::function<void(int done, int total)> progress;
  /// When set and true, no further claim is started (the claims under way finish): for a caller that
  /// interrupts the call and discards the incomplete certificate (the Python module's Ctrl-C).
  const std::atomic<bool>* stop = nullptr;
  /// Keep the proof of every claim the branch and bound proves (CertificateEntry::proof; proof_export.hpp).
  bool record_proofs = false;
  /// A duality pass at half the observed margin that cannot finish goes on at margin 0 in its own tree
  /// (ProverOptions::fall_back_to_zero_margin) instead of a pass from scratch: fewer boxes, but a proof
  /// that keeps the leaves decided at the margin (larger files). Set by the sweep, which records no proofs.
  bool fall_back_to_zero_margin = false;
  /// Symmetry (claim_symmetry.hpp, docs/certify.md "How a claim is proved", 8.): a listed claim whose U_ad is
  /// symmetric is tried first on the ray p̂ = (r, 0) with v relaxed to the k_b ball. False: only the groups of
  /// U_ad itself (the wedge or the quadrant).
  bool ball_relaxation = true;
};

struct CertificateEntry;

/// What a proof file needs: the claim as it was decided, and the proof — the branch and bound's split tree, or
/// the data of an exact proof.
struct ClaimProof {
  /// The branch and bound's (`record`): "box" (the claim's function), "duality" (dual_claim), "qp-feasible"
  /// (feasibility_claim). Exact: "assumption" (the parameter set's numbers), "markov" (`markov`), "closed-form"
  /// (activation.range: the entry's `activation` and the set's tags),
  /// "exact-multipliers" (`multipliers`), "attained-margin" (`attained`); "share-lemmas" (`lemmas`: a
  /// `<family>.sampled` claim by each robot's share lemma, each with its own proof).
  std::string kind;
  verify::ClaimId id = verify::ClaimId::cor1_boundary;  ///< box, duality
  Family family = Family::cor1;                         ///< qp-feasible
  verify::ClaimConstants<double> constants{};           ///< qp-feasible: the condition and rho_max only
  verify::ClaimOptions options;
  VelocityBox v_box;  ///< the parameter set's U_ad (inputs.v_box)
  double Ts = 0.0;    ///< safety.Ts
  double required_margin = 0.0;
  /// box, duality: the domain was reduced by this symmetry of the claim (claim_symmetry.hpp)
  ClaimSymmetry symmetry = ClaimSymmetry::none;
  ProofRecord record;
  std::optional<AssumptionResult> assumption;             ///< assumption
  std::optional<MarkovMargin> markov;                     ///< markov
  std::optional<ExactMultiplierCertificate> multipliers;  ///< exact-multipliers
  std::optional<AttainedMarginCertificate> attained;      ///< attained-margin
  /// share-lemmas: per robot whose constants differ, the lemma as an entry of `<family>.everywhere` (with its
  /// share_hold_time, or the plain everywhere form at T = 1/(2 alpha)) that carries its proof
  std::vector<std::shared_ptr<const CertificateEntry>> lemmas;
  /// share-lemmas, closed by this certificate's `<family>.everywhere` proofs: their proof files, named (a
  /// sibling in the same proof directory, with its digest: proof_export.hpp), not embedded
  std::vector<std::string> lemma_files;
  /// share-lemmas: the other robot's condition constants in the claim's view — its own w and γ
  /// (ParameterSet::condition_params), the rest the claim's — which the other robot's lemma must carry
  std::optional<ConditionParams<double>> other_robot;
};

/// `<family>.sampled`: how long the inputs may be held (docs/theory.md, "Safety between samples").
struct HoldTime {
  double Ts = 0.0;                     ///< the set's sample period (safety.Ts), at which the verdict is given
  double closed_form = 0.0;            ///< 1/(2 alpha): the share lemma is the everywhere form (4.5) divided by alpha
  bool closed_form_confirmed = false;  ///< the share lemma proved at that value
  double largest_proved = 0.0;         ///< largest T_s at which both robots' share lemmas were proved (0: none)
  double smallest_unproved = 0.0;      ///< the bisection's upper end: not proved (or falsified) there
  int bisection_steps = 0;
};

struct CertificateEntry {
  std::string id;
  int robot = 1;
  std::optional<double> share;  ///< the robot's share w when --shares set it (else safety.w)
  std::string statement;
  ProofStatus status = ProofStatus::unknown;
  std::string method;
  /// Margin (how far from failing, in the units of the conclusion): proved → certified lower bound
  /// (≥ 0); falsified → −violation of the witness (< 0). Unset when not known.
  std::optional<double> margin;
  std::optional<double> margin_observed;  ///< the witness search's best: the true margin is at most this
  std::vector<std::pair<std::string, std::string>> witness;          ///< named exact values
  std::vector<std::pair<std::string, std::string>> witness_decimal;  ///< the same in decimals (empty: as `witness`)
  std::optional<verify::ExactEvaluation> exact;                      ///< sides of every inequality at the witness
  double coverage = 0.0;
  std::string stopped_by;  ///< the prover's last pass: "complete", "box budget", "time budget", ...
  long boxes = 0;
  long evaluations = 0;
  std::uint64_t seed = 0;
  double seconds = 0.0;
  std::string note;
  std::optional<HoldTime> hold_time;         ///< `<family>.sampled` only
  std::optional<ActivationRoom> activation;  ///< `activation.range` only
  std::shared_ptr<const ClaimProof> proof;   ///< proved by the branch and bound with CertifyOptions::record_proofs
};

struct Certificate {
  std::string parameter_file;
  ParameterSet params;
  CertifyOptions options;
  double per_claim_seconds = 0.0;
  std::vector<CertificateEntry> entries;
  std::vector<FeasibilityRegion> feasibility;  ///< one per family and robot (when qp.feasible.* requested)
  /// A decaying ISS bound (Ṁ < 0): M(t) = M e^{−λt} and when the inclusion (4.11) first fails along it.
  std::optional<verify::InclusionOverDecay> iss_decay;
  std::vector<JointFeasibility> joint;  ///< one per family and robot (when qp.joint.* requested)
  double seconds = 0.0;

  int count(ProofStatus s) const;
  /// 0 every requested claim proved; 1 some falsified; 3 none falsified, some unknown.
  int exit_status() const;
};

/// Decides the requested claims. Throws InputError for unknown claim ids.
Certificate certify_parameter_set(const ParameterSet& ps, const std::string& parameter_file, const CertifyOptions& opt);

/// The certificate as JSON (kCertificateSchema; docs/certify.md).
nlohmann::json to_json(const Certificate& cert);
/// The Markdown report; `figure` is the feasibility figure's path relative to the report (or empty).
std::string to_markdown(const Certificate& cert, const std::string& figure);

}  // namespace relsafe::certify
