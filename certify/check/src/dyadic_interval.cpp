#include "relsafe/proofcheck/dyadic_interval.hpp"

#include <algorithm>
#include <cmath>

namespace relsafe::proofcheck {

static_assert(GMP_NUMB_BITS == 64 && GMP_NAIL_BITS == 0, "the inline mantissa assumes 64-bit limbs without nails");
static_assert(kPrecisionBits + 1 <= 2 * 64, "a rounded mantissa (|m| <= 2^kPrecisionBits) must fit in two limbs");

namespace {

/// The per-thread integer temporaries every operation computes in: allocated once, reused (GMP grows an
/// mpz only when a value needs more limbs than it has, and never shrinks it).
struct Scratch {
  mpz_class x, y, z;
  Scratch() {
    for (mpz_class* v : {&x, &y, &z}) mpz_realloc2(v->get_mpz_t(), 8 * 64);
  }
};
Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

/// The number of bits of |m| (0 for 0), from the limbs.
long bit_length(mpz_srcptr m) {
  const mp_size_t n = mpz_size(m);
  if (n == 0) return 0;
  const mp_limb_t top = mpz_getlimbn(m, n - 1);
  return 64 * static_cast<long>(n - 1) + (64 - __builtin_clzl(top));
}

/// z ← z·2^s (s ≥ 0), in place.
void shift_left(mpz_ptr z, long s) {
  if (s > 0) mpz_mul_2exp(z, z, static_cast<mp_bitcnt_t>(s));
}

}  // namespace

mpz_srcptr Dyadic::view(__mpz_struct& storage) const { return mpz_roinit_n(&storage, limbs_.data(), size_); }

// Rounding: with s = bits(z) − kPrecisionBits > 0, floor(z / 2^s)·2^(e+s) ≤ z·2^e ≤ ceil(z / 2^s)·2^(e+s)
// (mpz_fdiv_q_2exp and mpz_cdiv_q_2exp round towards −∞ and +∞ for either sign), and |z| < 2^bits gives
// |z / 2^s| < 2^kPrecisionBits, so the rounded mantissa has |m| ≤ 2^kPrecisionBits. With s ≤ 0 z is kept.
Dyadic Dyadic::rounded(mpz_ptr z, long e, Round r) {
  Dyadic out;
  if (mpz_sgn(z) == 0) return out;
  const long excess = bit_length(z) - kPrecisionBits;
  if (excess > 0) {
    if (r == Round::down) mpz_fdiv_q_2exp(z, z, static_cast<mp_bitcnt_t>(excess));
    else mpz_cdiv_q_2exp(z, z, static_cast<mp_bitcnt_t>(excess));
    e += excess;
  }
  const auto n = static_cast<int>(mpz_size(z));
  if (n > 2) throw std::logic_error("proofcheck: a rounded mantissa does not fit in two limbs");
  for (int i = 0; i < n; ++i) out.limbs_[static_cast<std::size_t>(i)] = mpz_getlimbn(z, i);
  out.size_ = mpz_sgn(z) < 0 ? -n : n;
  out.exp_ = e;
  return out;
}

Dyadic::Dyadic(double x) {
  if (!std::isfinite(x)) throw std::invalid_argument("proofcheck: a number that is not finite");
  if (x == 0.0) return;
  int k = 0;
  const double f = std::frexp(x, &k);  // x = f·2^k, 1/2 ≤ |f| < 1: f·2^53 is an integer of 53 bits, exactly
  const auto m = static_cast<long long>(std::ldexp(f, 53));
  limbs_[0] = static_cast<mp_limb_t>(m < 0 ? -m : m);
  size_ = m < 0 ? -1 : 1;
  exp_ = k - 53;
}

Dyadic Dyadic::of(const mpz_class& m, long e, Round r) {
  mpz_class& z = scratch().z;
  z = m;
  return rounded(z.get_mpz_t(), e, r);
}

Dyadic Dyadic::of(const mpq_class& q, Round r) {
  Scratch& s = scratch();
  const mpz_class& num = q.get_num();
  const mpz_class& den = q.get_den();
  if (mpz_popcount(den.get_mpz_t()) == 1) {  // q = num / 2^k: its mantissa is num, rounded only beyond the precision
    s.z = num;
    return rounded(s.z.get_mpz_t(), -static_cast<long>(mpz_sizeinbase(den.get_mpz_t(), 2) - 1), r);
  }
  // floor or ceil of num·2^k / den, with k giving the quotient more than kPrecisionBits bits; times 2^−k.
  const long k = std::max(0L, kPrecisionBits + 2 + bit_length(den.get_mpz_t()) - bit_length(num.get_mpz_t()));
  s.x = num;
  shift_left(s.x.get_mpz_t(), k);
  if (r == Round::down) mpz_fdiv_q(s.z.get_mpz_t(), s.x.get_mpz_t(), den.get_mpz_t());
  else mpz_cdiv_q(s.z.get_mpz_t(), s.x.get_mpz_t(), den.get_mpz_t());
  return rounded(s.z.get_mpz_t(), -k, r);
}

mpz_class Dyadic::mantissa() const {
  __mpz_struct v;
  return mpz_class(view(v));
}

mpq_class times_power_of_two(const mpz_class& m, long e) {
  mpq_class q(m);
  if (e >= 0) q.get_num() <<= static_cast<mp_bitcnt_t>(e);
  else q.get_den() <<= static_cast<mp_bitcnt_t>(-e);
  q.canonicalize();
  return q;
}

mpq_class Dyadic::to_mpq() const { return times_power_of_two(mantissa(), exp_); }

namespace {
/// The top of |x|: 2^(t−1) ≤ |x| < 2^t for x ≠ 0.
long top(const Dyadic& x, mpz_srcptr m) { return bit_length(m) + x.exponent(); }
}  // namespace

int compare(const Dyadic& a, const Dyadic& b) {
  const int sa = a.sign(), sb = b.sign();
  if (sa != sb) return sa < sb ? -1 : 1;
  if (sa == 0) return 0;
  __mpz_struct va, vb;
  mpz_srcptr ma = a.view(va), mb = b.view(vb);
  const long ta = top(a, ma), tb = top(b, mb);
  if (ta != tb) return (ta > tb ? 1 : -1) * sa;  // the magnitudes lie in disjoint ranges [2^(t−1), 2^t)
  // Equal tops: |e_a − e_b| ≤ kPrecisionBits + 1, so aligning the exponents costs a bounded shift.
  Scratch& s = scratch();
  const long e = std::min(a.exponent(), b.exponent());
  mpz_mul_2exp(s.x.get_mpz_t(), ma, static_cast<mp_bitcnt_t>(a.exponent() - e));
  mpz_mul_2exp(s.y.get_mpz_t(), mb, static_cast<mp_bitcnt_t>(b.exponent() - e));
  const int c = mpz_cmp(s.x.get_mpz_t(), s.y.get_mpz_t());
  return c < 0 ? -1 : (c > 0 ? 1 : 0);
}

// a + b. The exact sum is formed with exponents aligned, then rounded. When one operand lies entirely
// below the other's rounding grid (|b| < 2^g, g = top(a) − kPrecisionBits − 2), aligning it could cost an
// unbounded shift; it is replaced by b' = 0 when the rounding goes its way (rounding down with b > 0:
// a ≤ a + b; up with b < 0: a ≥ a + b) and otherwise by b' = sign(b)·2^g, which |b| < 2^g puts on the
// far side (a − 2^g ≤ a + b when rounding down, a + 2^g ≥ a + b when rounding up). a + b' then needs a
// shift of at most kPrecisionBits + 2 bits and rounds to a or its neighbour on the P-bit grid.
Dyadic add(const Dyadic& a, const Dyadic& b, Round r) {
  if (b.sign() == 0) return a;
  if (a.sign() == 0) return b;
  __mpz_struct va, vb;
  mpz_srcptr ma = a.view(va), mb = b.view(vb);
  const long ta = top(a, ma), tb = top(b, mb);
  Scratch& s = scratch();
  const auto far_apart = [&](const Dyadic& big, mpz_srcptr mbig, long tbig, const Dyadic& small) -> Dyadic {
    const bool favourable = (r == Round::down) == (small.sign() > 0);
    if (favourable) return big;
    const long g = tbig - kPrecisionBits - 2;
    mpz_mul_2exp(s.z.get_mpz_t(), mbig, static_cast<mp_bitcnt_t>(big.exponent() - g));  // big·2^−g, an integer
    if (small.sign() > 0) mpz_add_ui(s.z.get_mpz_t(), s.z.get_mpz_t(), 1);
    else mpz_sub_ui(s.z.get_mpz_t(), s.z.get_mpz_t(), 1);
    return Dyadic::rounded(s.z.get_mpz_t(), g, r);
  };
  if (tb <= ta - kPrecisionBits - 2) return far_apart(a, ma, ta, b);
  if (ta <= tb - kPrecisionBits - 2) return far_apart(b, mb, tb, a);
  // Otherwise |e_a − e_b| ≤ 2·kPrecisionBits + 4: the exact sum in a bounded number of limbs.
  const long e = std::min(a.exponent(), b.exponent());
  mpz_mul_2exp(s.x.get_mpz_t(), ma, static_cast<mp_bitcnt_t>(a.exponent() - e));
  mpz_mul_2exp(s.y.get_mpz_t(), mb, static_cast<mp_bitcnt_t>(b.exponent() - e));
  mpz_add(s.z.get_mpz_t(), s.x.get_mpz_t(), s.y.get_mpz_t());
  return Dyadic::rounded(s.z.get_mpz_t(), e, r);
}

// a·b = (m_a·m_b)·2^(e_a + e_b) exactly, then rounded.
Dyadic mul(const Dyadic& a, const Dyadic& b, Round r) {
  if (a.sign() == 0 || b.sign() == 0) return Dyadic();
  __mpz_struct va, vb;
  Scratch& s = scratch();
  mpz_mul(s.z.get_mpz_t(), a.view(va), b.view(vb));
  return Dyadic::rounded(s.z.get_mpz_t(), a.exponent() + b.exponent(), r);
}

// a/b: q = floor (down) or ceil (up) of m_a·2^k / m_b, exactly as mpz_fdiv_q / mpz_cdiv_q give it, so
// q·2^(e_a − e_b − k) ≤ a/b (down) or ≥ a/b (up); k gives q more than kPrecisionBits bits, then rounded
// once more the same way.
Dyadic div(const Dyadic& a, const Dyadic& b, Round r) {
  if (b.sign() == 0) throw std::domain_error("proofcheck: division by 0");
  if (a.sign() == 0) return Dyadic();
  __mpz_struct va, vb;
  mpz_srcptr ma = a.view(va), mb = b.view(vb);
  Scratch& s = scratch();
  const long k = std::max(0L, kPrecisionBits + 2 + bit_length(mb) - bit_length(ma));
  mpz_mul_2exp(s.x.get_mpz_t(), ma, static_cast<mp_bitcnt_t>(k));
  if (r == Round::down) mpz_fdiv_q(s.z.get_mpz_t(), s.x.get_mpz_t(), mb);
  else mpz_cdiv_q(s.z.get_mpz_t(), s.x.get_mpz_t(), mb);
  return Dyadic::rounded(s.z.get_mpz_t(), a.exponent() - b.exponent() - k, r);
}

// √a for a = m·2^e ≥ 0: with e made even (m·2, e − 1 when odd) and n = m·4^k (k giving the root more than
// kPrecisionBits bits), mpz_sqrtrem gives root and rem = n − root²; the checks 0 ≤ rem ≤ 2·root say
// root² ≤ n < (root + 1)², so root·2^((e−2k)/2) ≤ √a ≤ (root + [rem ≠ 0])·2^((e−2k)/2).
Dyadic sqrt(const Dyadic& a, Round r) {
  if (a.sign() < 0) throw std::domain_error("proofcheck: the square root of a negative number");
  if (a.sign() == 0) return Dyadic();
  __mpz_struct va;
  Scratch& s = scratch();
  mpz_set(s.x.get_mpz_t(), a.view(va));
  long e = a.exponent();
  if (e % 2 != 0) {
    mpz_mul_2exp(s.x.get_mpz_t(), s.x.get_mpz_t(), 1);
    e -= 1;
  }
  // bits(m) ≤ kPrecisionBits + 2, so k > 0 and bits(n) = bits(m) + 2k ≥ 2·kPrecisionBits + 2.
  const long k = std::max(0L, (2 * kPrecisionBits + 3 - bit_length(s.x.get_mpz_t())) / 2);
  mpz_mul_2exp(s.x.get_mpz_t(), s.x.get_mpz_t(), static_cast<mp_bitcnt_t>(2 * k));
  mpz_sqrtrem(s.z.get_mpz_t(), s.y.get_mpz_t(), s.x.get_mpz_t());  // z = root, y = rem
  mpz_mul_2exp(s.x.get_mpz_t(), s.z.get_mpz_t(), 1);               // x = 2·root
  if (mpz_sgn(s.y.get_mpz_t()) < 0 || mpz_cmp(s.y.get_mpz_t(), s.x.get_mpz_t()) > 0)
    throw std::logic_error("proofcheck: an integer square root failed its check");
  if (r == Round::up && mpz_sgn(s.y.get_mpz_t()) != 0) mpz_add_ui(s.z.get_mpz_t(), s.z.get_mpz_t(), 1);
  return Dyadic::rounded(s.z.get_mpz_t(), (e - 2 * k) / 2, r);
}

DyadicInterval::DyadicInterval(const Dyadic& lo, const Dyadic& hi) : lo_(lo), hi_(hi) {
  if (lo_ > hi_) throw std::invalid_argument("proofcheck: an interval with lo > hi");
}

DyadicInterval operator+(const DyadicInterval& a, const DyadicInterval& b) {
  return DyadicInterval(add(a.lo_, b.lo_, Round::down), add(a.hi_, b.hi_, Round::up), 0);
}
DyadicInterval operator-(const DyadicInterval& a, const DyadicInterval& b) {
  return DyadicInterval(add(a.lo_, -b.hi_, Round::down), add(a.hi_, -b.lo_, Round::up), 0);
}

// The product's end points by the signs of the factors (the classical case table: each end is the product of
// the end points that extremize it), each rounded outward; both factors straddling 0 take the min (max) of two
// products — of their rounded values, which is the rounded min (max) since rounding is monotone.
DyadicInterval operator*(const DyadicInterval& a, const DyadicInterval& b) {
  const auto lo = [](const Dyadic& x, const Dyadic& y) { return mul(x, y, Round::down); };
  const auto hi = [](const Dyadic& x, const Dyadic& y) { return mul(x, y, Round::up); };
  const Dyadic zero;
  if (&a == &b) {  // a square: ≥ 0
    if (a.lo_.sign() >= 0) return DyadicInterval(lo(a.lo_, a.lo_), hi(a.hi_, a.hi_), 0);
    if (a.hi_.sign() <= 0) return DyadicInterval(lo(a.hi_, a.hi_), hi(a.lo_, a.lo_), 0);
    return DyadicInterval(zero, std::max(hi(a.lo_, a.lo_), hi(a.hi_, a.hi_)), 0);
  }
  const int ca = a.lo_.sign() >= 0 ? 1 : (a.hi_.sign() <= 0 ? -1 : 0);  // ≥ 0, ≤ 0, or straddling 0
  const int cb = b.lo_.sign() >= 0 ? 1 : (b.hi_.sign() <= 0 ? -1 : 0);
  const Dyadic &al = a.lo_, &ah = a.hi_, &bl = b.lo_, &bh = b.hi_;
  if (ca == 1) {
    if (cb == 1) return DyadicInterval(lo(al, bl), hi(ah, bh), 0);
    if (cb == -1) return DyadicInterval(lo(ah, bl), hi(al, bh), 0);
    return DyadicInterval(lo(ah, bl), hi(ah, bh), 0);
  }
  if (ca == -1) {
    if (cb == 1) return DyadicInterval(lo(al, bh), hi(ah, bl), 0);
    if (cb == -1) return DyadicInterval(lo(ah, bh), hi(al, bl), 0);
    return DyadicInterval(lo(al, bh), hi(al, bl), 0);
  }
  if (cb == 1) return DyadicInterval(lo(al, bh), hi(ah, bh), 0);
  if (cb == -1) return DyadicInterval(lo(ah, bl), hi(al, bl), 0);
  return DyadicInterval(std::min(lo(al, bh), lo(ah, bl)), std::max(hi(al, bl), hi(ah, bh)), 0);
}

// For b > 0, x/y over x ∈ a, y ∈ b is smallest at x = a.lo with y = b.hi (a.lo ≥ 0) or y = b.lo (a.lo < 0),
// and largest at x = a.hi with y = b.lo (a.hi ≥ 0) or y = b.hi (a.hi < 0). For b < 0, a/b = (−a)/(−b).
DyadicInterval operator/(const DyadicInterval& a, const DyadicInterval& b) {
  if (b.hi_.sign() < 0) return (-a) / (-b);
  if (b.lo_.sign() <= 0) throw std::domain_error("proofcheck: division by an interval that contains 0");
  return DyadicInterval(div(a.lo_, a.lo_.sign() >= 0 ? b.hi_ : b.lo_, Round::down),
                        div(a.hi_, a.hi_.sign() >= 0 ? b.lo_ : b.hi_, Round::up), 0);
}

DyadicInterval dyadic_sqrt(const DyadicInterval& x) {
  const Dyadic zero;
  return DyadicInterval(x.lo().sign() > 0 ? sqrt(x.lo(), Round::down) : zero,
                        x.hi().sign() > 0 ? sqrt(x.hi(), Round::up) : zero);
}
DyadicInterval dyadic_max(const DyadicInterval& a, const DyadicInterval& b) {
  return DyadicInterval(std::max(a.lo(), b.lo()), std::max(a.hi(), b.hi()));
}
DyadicInterval intersect(const DyadicInterval& a, const DyadicInterval& b) {
  const Dyadic& lo = std::max(a.lo(), b.lo());
  const Dyadic& hi = std::min(a.hi(), b.hi());
  return lo <= hi ? DyadicInterval(lo, hi) : a;
}

DyadicDual DyadicDual::operator-() const {
  DyadicDual r;
  r.v = -v;
  r.n = n;
  for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) r.d[j] = -d[j];
  r.unbounded = unbounded;
  return r;
}
DyadicDual operator+(const DyadicDual& a, const DyadicDual& b) {
  DyadicDual r;
  r.v = a.v + b.v;
  r.n = std::max(a.n, b.n);
  for (std::size_t j = 0; j < static_cast<std::size_t>(r.n); ++j) r.d[j] = a.d[j] + b.d[j];
  r.unbounded = a.unbounded || b.unbounded;
  return r;
}
DyadicDual operator-(const DyadicDual& a, const DyadicDual& b) {
  DyadicDual r;
  r.v = a.v - b.v;
  r.n = std::max(a.n, b.n);
  for (std::size_t j = 0; j < static_cast<std::size_t>(r.n); ++j) r.d[j] = a.d[j] - b.d[j];
  r.unbounded = a.unbounded || b.unbounded;
  return r;
}
DyadicDual operator*(const DyadicDual& a, const DyadicDual& b) {
  DyadicDual r;
  r.unbounded = a.unbounded || b.unbounded;
  r.n = std::max(a.n, b.n);
  const auto dim = static_cast<std::size_t>(r.n);
  if (&a == &b) {  // a square: value ≥ 0, gradient 2a·∇a
    r.v = a.v * a.v;
    const DyadicInterval two_a = DyadicInterval(2.0) * a.v;
    for (std::size_t j = 0; j < dim; ++j) r.d[j] = two_a * a.d[j];
    return r;
  }
  r.v = a.v * b.v;
  for (std::size_t j = 0; j < dim; ++j) {
    if (j >= static_cast<std::size_t>(b.n)) r.d[j] = b.v * a.d[j];       // b constant in x_j
    else if (j >= static_cast<std::size_t>(a.n)) r.d[j] = a.v * b.d[j];  // a constant in x_j
    else r.d[j] = a.v * b.d[j] + b.v * a.d[j];
  }
  return r;
}
DyadicDual operator/(const DyadicDual& a, const DyadicDual& b) {
  DyadicDual r;
  r.unbounded = a.unbounded || b.unbounded;
  r.v = a.v / b.v;
  r.n = std::max(a.n, b.n);
  for (std::size_t j = 0; j < static_cast<std::size_t>(r.n); ++j) r.d[j] = (a.d[j] - r.v * b.d[j]) / b.v;
  return r;
}

DyadicDual dual_sqrt(const DyadicDual& x) {
  DyadicDual r;
  r.v = dyadic_sqrt(x.v);
  if (r.v.lo().sign() <= 0 || x.unbounded) {
    r.unbounded = true;
    return r;
  }
  const DyadicInterval two_root = DyadicInterval(2.0) * r.v;
  r.n = x.n;
  for (std::size_t j = 0; j < static_cast<std::size_t>(r.n); ++j) r.d[j] = x.d[j] / two_root;
  return r;
}

DyadicDual dual_max(const DyadicDual& a, const DyadicDual& b) {
  if (a.v.lo() >= b.v.hi()) return a;
  if (b.v.lo() >= a.v.hi()) return b;
  DyadicDual r;
  r.v = dyadic_max(a.v, b.v);
  r.unbounded = a.unbounded || b.unbounded;
  r.n = std::max(a.n, b.n);
  for (std::size_t j = 0; j < static_cast<std::size_t>(r.n); ++j)
    r.d[j] = DyadicInterval(std::min(a.d[j].lo(), b.d[j].lo()), std::max(a.d[j].hi(), b.d[j].hi()));
  return r;
}

}  // namespace relsafe::proofcheck
