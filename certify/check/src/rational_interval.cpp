#include "relsafe/proofcheck/rational_interval.hpp"

#include <algorithm>

namespace relsafe::proofcheck {

namespace {

/// floor(log2 |q|) for q ≠ 0.
long floor_log2(const mpq_class& q) {
  const mpz_class num = abs(q.get_num());
  const mpz_class& den = q.get_den();
  long e = static_cast<long>(mpz_sizeinbase(num.get_mpz_t(), 2)) - static_cast<long>(mpz_sizeinbase(den.get_mpz_t(), 2));
  // |q| ≥ 2^e ⇔ num ≥ den·2^e
  mpz_class lhs = num, rhs = den;
  if (e >= 0)
    rhs <<= static_cast<mp_bitcnt_t>(e);
  else
    lhs <<= static_cast<mp_bitcnt_t>(-e);
  return lhs >= rhs ? e : e - 1;
}

bool contains_zero(const RationalInterval& x) { return x.lo() <= 0 && x.hi() >= 0; }

RationalInterval outward(const mpq_class& lo, const mpq_class& hi) {
  return RationalInterval(round_dyadic(lo, kPrecisionBits, false), round_dyadic(hi, kPrecisionBits, true));
}

}  // namespace

mpq_class times_power_of_two(const mpz_class& m, long e) {
  mpq_class r(m);
  if (e >= 0)
    r.get_num() <<= static_cast<mp_bitcnt_t>(e);
  else
    r.get_den() <<= static_cast<mp_bitcnt_t>(-e);
  r.canonicalize();
  return r;
}

mpq_class round_dyadic(const mpq_class& q, int bits, bool up) {
  if (sgn(q) == 0) return q;
  const mpz_class& den = q.get_den();
  if (mpz_popcount(den.get_mpz_t()) == 1 &&
      mpz_sizeinbase(q.get_num().get_mpz_t(), 2) <= static_cast<std::size_t>(bits))
    return q;  // already a dyadic rational of at most `bits` bits
  const long k = bits - 1 - floor_log2(q);  // |q|·2^k ∈ [2^(bits−1), 2^bits)
  mpz_class scaled_num = q.get_num(), scaled_den = den;
  if (k >= 0)
    scaled_num <<= static_cast<mp_bitcnt_t>(k);
  else
    scaled_den <<= static_cast<mp_bitcnt_t>(-k);
  mpz_class m;
  if (up)
    mpz_cdiv_q(m.get_mpz_t(), scaled_num.get_mpz_t(), scaled_den.get_mpz_t());
  else
    mpz_fdiv_q(m.get_mpz_t(), scaled_num.get_mpz_t(), scaled_den.get_mpz_t());
  return times_power_of_two(m, -k);
}

namespace {
/// floor(√q·2^k) for the k that gives about `bits` bits, and k.
std::pair<mpz_class, long> scaled_root(const mpq_class& q, int bits) {
  // √(n/d) = √(n·d)/d; with n·d·4^k the integer root has about `bits` bits.
  const mpz_class nd = q.get_num() * q.get_den();
  const long have = static_cast<long>(mpz_sizeinbase(nd.get_mpz_t(), 2)) / 2;
  const long k = std::max(0L, static_cast<long>(bits) - have);
  mpz_class x = nd;
  x <<= static_cast<mp_bitcnt_t>(2 * k);
  mpz_class r;
  mpz_sqrt(r.get_mpz_t(), x.get_mpz_t());
  return {r, k};
}
}  // namespace

mpq_class sqrt_lower(const mpq_class& q, int bits) {
  if (sgn(q) <= 0) return mpq_class(0);
  const auto [r, k] = scaled_root(q, bits);
  mpq_class lo = times_power_of_two(r, -k) / q.get_den();
  if (lo * lo > q) throw std::logic_error("proofcheck: square-root lower bound failed its check");
  return round_dyadic(lo, bits, false);
}

mpq_class sqrt_upper(const mpq_class& q, int bits) {
  if (sgn(q) <= 0) return mpq_class(0);
  const auto [r, k] = scaled_root(q, bits);
  mpq_class hi = times_power_of_two(mpz_class(r + 1), -k) / q.get_den();
  if (hi * hi < q) throw std::logic_error("proofcheck: square-root upper bound failed its check");
  return round_dyadic(hi, bits, true);
}

RationalInterval::RationalInterval(const mpq_class& lo, const mpq_class& hi) : lo_(lo), hi_(hi) {
  if (lo_ > hi_) throw std::invalid_argument("proofcheck: an interval with lo > hi");
}

RationalInterval RationalInterval::operator-() const { return RationalInterval(mpq_class(-hi_), mpq_class(-lo_)); }

RationalInterval operator+(const RationalInterval& a, const RationalInterval& b) {
  return outward(a.lo_ + b.lo_, a.hi_ + b.hi_);
}
RationalInterval operator-(const RationalInterval& a, const RationalInterval& b) {
  return outward(a.lo_ - b.hi_, a.hi_ - b.lo_);
}
RationalInterval operator*(const RationalInterval& a, const RationalInterval& b) {
  if (&a == &b) {  // a square
    const mpq_class l2 = a.lo_ * a.lo_, h2 = a.hi_ * a.hi_;
    if (a.lo_ >= 0) return outward(l2, h2);
    if (a.hi_ <= 0) return outward(h2, l2);
    return outward(mpq_class(0), std::max(l2, h2));
  }
  if (a.lo_ == a.hi_ && b.lo_ == b.hi_) {
    const mpq_class p = a.lo_ * b.lo_;
    return outward(p, p);
  }
  const mpq_class p[4] = {a.lo_ * b.lo_, a.lo_ * b.hi_, a.hi_ * b.lo_, a.hi_ * b.hi_};
  return outward(*std::min_element(p, p + 4), *std::max_element(p, p + 4));
}
RationalInterval operator/(const RationalInterval& a, const RationalInterval& b) {
  if (contains_zero(b)) throw std::domain_error("proofcheck: division by an interval that contains 0");
  const mpq_class p[4] = {a.lo_ / b.lo_, a.lo_ / b.hi_, a.hi_ / b.lo_, a.hi_ / b.hi_};
  return outward(*std::min_element(p, p + 4), *std::max_element(p, p + 4));
}

RationalInterval rational_sqrt(const RationalInterval& x) {
  return RationalInterval(sqrt_lower(x.lo(), kPrecisionBits), sqrt_upper(x.hi(), kPrecisionBits));
}
RationalInterval rational_max(const RationalInterval& a, const RationalInterval& b) {
  return RationalInterval(std::max(a.lo(), b.lo()), std::max(a.hi(), b.hi()));
}
RationalInterval intersect(const RationalInterval& a, const RationalInterval& b) {
  const mpq_class& lo = std::max(a.lo(), b.lo());
  const mpq_class& hi = std::min(a.hi(), b.hi());
  return lo <= hi ? RationalInterval(lo, hi) : a;
}

RationalDual RationalDual::operator-() const {
  RationalDual r;
  r.v = -v;
  r.n = n;
  for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) r.d[j] = -d[j];
  r.unbounded = unbounded;
  return r;
}
RationalDual operator+(const RationalDual& a, const RationalDual& b) {
  RationalDual r;
  r.v = a.v + b.v;
  r.n = std::max(a.n, b.n);
  for (std::size_t j = 0; j < static_cast<std::size_t>(r.n); ++j) r.d[j] = a.d[j] + b.d[j];
  r.unbounded = a.unbounded || b.unbounded;
  return r;
}
RationalDual operator-(const RationalDual& a, const RationalDual& b) {
  RationalDual r;
  r.v = a.v - b.v;
  r.n = std::max(a.n, b.n);
  for (std::size_t j = 0; j < static_cast<std::size_t>(r.n); ++j) r.d[j] = a.d[j] - b.d[j];
  r.unbounded = a.unbounded || b.unbounded;
  return r;
}
RationalDual operator*(const RationalDual& a, const RationalDual& b) {
  RationalDual r;
  r.unbounded = a.unbounded || b.unbounded;
  r.n = std::max(a.n, b.n);
  const auto dim = static_cast<std::size_t>(r.n);
  if (&a == &b) {  // a square: value ≥ 0, gradient 2a·∇a
    r.v = a.v * a.v;
    const RationalInterval two_a = RationalInterval(2.0) * a.v;
    for (std::size_t j = 0; j < dim; ++j) r.d[j] = two_a * a.d[j];
    return r;
  }
  r.v = a.v * b.v;
  for (std::size_t j = 0; j < dim; ++j) {
    if (j >= static_cast<std::size_t>(b.n)) r.d[j] = b.v * a.d[j];        // b constant in x_j
    else if (j >= static_cast<std::size_t>(a.n)) r.d[j] = a.v * b.d[j];  // a constant in x_j
    else r.d[j] = a.v * b.d[j] + b.v * a.d[j];
  }
  return r;
}
RationalDual operator/(const RationalDual& a, const RationalDual& b) {
  RationalDual r;
  r.unbounded = a.unbounded || b.unbounded;
  r.v = a.v / b.v;
  r.n = std::max(a.n, b.n);
  for (std::size_t j = 0; j < static_cast<std::size_t>(r.n); ++j) r.d[j] = (a.d[j] - r.v * b.d[j]) / b.v;
  return r;
}

RationalDual dual_sqrt(const RationalDual& x) {
  RationalDual r;
  r.v = rational_sqrt(x.v);
  if (!(r.v.lo() > 0) || x.unbounded) {
    r.unbounded = true;
    return r;
  }
  const RationalInterval two_root = RationalInterval(2.0) * r.v;
  r.n = x.n;
  for (std::size_t j = 0; j < static_cast<std::size_t>(r.n); ++j) r.d[j] = x.d[j] / two_root;
  return r;
}

RationalDual dual_max(const RationalDual& a, const RationalDual& b) {
  if (a.v.lo() >= b.v.hi()) return a;
  if (b.v.lo() >= a.v.hi()) return b;
  RationalDual r;
  r.v = rational_max(a.v, b.v);
  r.unbounded = a.unbounded || b.unbounded;
  r.n = std::max(a.n, b.n);
  for (std::size_t j = 0; j < static_cast<std::size_t>(r.n); ++j)
    r.d[j] = RationalInterval(std::min(a.d[j].lo(), b.d[j].lo()), std::max(a.d[j].hi(), b.d[j].hi()));
  return r;
}

}  // namespace relsafe::proofcheck
