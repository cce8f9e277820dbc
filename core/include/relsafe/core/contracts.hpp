#pragma once
/// @file contracts.hpp
/// Contract checks at the public entry points, in the manner of Drake's DRAKE_DEMAND / DRAKE_ASSERT:
///
///  - RELSAFE_DEMAND(condition, what): always checked. A violated precondition throws
///    std::invalid_argument("<function>: <what>"). For preconditions of calls whose cost dwarfs a branch
///    (constructors, a campaign, a certificate), where a violation would otherwise give a wrong answer.
///  - RELSAFE_ASSERT(condition): checked in builds without NDEBUG (Debug, so the CI build) or with
///    RELSAFE_ASSERT_ARMED defined, compiled out otherwise, so it may sit on hot paths (a filter call, a QP,
///    an EKF step). A violation is a bug of the caller, not bad input: it prints the condition and where it
///    failed and aborts.
///
/// Bad user input never reaches these: the loaders refuse it with relsafe::InputError (the file, the key and
/// what was expected; relsafe/sim/input_error.hpp).
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace relsafe::detail {

[[noreturn]] inline void contract_abort(const char* condition, const char* function, const char* file, int line) {
  std::fprintf(stderr, "relsafe: assertion failed: %s in %s (%s:%d)\n", condition, function, file, line);
  std::abort();
}

[[noreturn]] inline void contract_throw(const char* function, const std::string& what) {
  throw std::invalid_argument(std::string(function) + ": " + what);
}

}  // namespace relsafe::detail

#define RELSAFE_DEMAND(condition, what)                                    \
  do {                                                                     \
    if (!(condition)) ::relsafe::detail::contract_throw(__func__, (what)); \
  } while (false)

#if !defined(NDEBUG) || defined(RELSAFE_ASSERT_ARMED)
#define RELSAFE_ASSERT_IS_ARMED 1
#define RELSAFE_ASSERT(condition)                                                                  \
  do {                                                                                             \
    if (!(condition)) ::relsafe::detail::contract_abort(#condition, __func__, __FILE__, __LINE__); \
  } while (false)
#else
#define RELSAFE_ASSERT_IS_ARMED 0
#define RELSAFE_ASSERT(condition) \
  do {                            \
  } while (false)
#endif
