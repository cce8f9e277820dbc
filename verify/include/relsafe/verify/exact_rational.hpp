#pragma once
/// @file exact_rational.hpp
/// The one double → exact-rational conversion of the analysis layers. Every finite double is a dyadic
/// rational, so the conversion is exact; a NaN or an infinity has no rational value (and GMP would stop
/// the process with SIGFPE), so it throws instead. Input validation keeps such values out
/// (parameter_schema.hpp); reaching the throw is a programming error, reported, never a signal.
#include <CGAL/Gmpq.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace relsafe::verify {

inline CGAL::Gmpq exact_rational(double x) {
  if (!std::isfinite(x))
    throw std::domain_error("relsafe::verify: a non-finite value (" + std::to_string(x) +
                            ") reached the exact arithmetic; its inputs should have been refused");
  return CGAL::Gmpq(x);
}

}  // namespace relsafe::verify
