// The command line's failure statuses (docs/security.md): 2 names bad input, 70 an internal error, so that a
// CI gate can tell both from a falsified claim (1).
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "relsafe/sim/input_error.hpp"

namespace relsafe::cli {
namespace {

TEST(ExitStatus, BadInputIsTwoAndNamesTheFileKeyAndExpectation) {
  ::testing::internal::CaptureStderr();
  const int status = report_failure(InputError("params.yaml", "safety.R", "expected a number > 0, got '-1'"));
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(status, 2);
  EXPECT_EQ(err, "relsafe: error: params.yaml: key 'safety.R': expected a number > 0, got '-1'\n");
}

TEST(ExitStatus, AnyOtherExceptionIsAnInternalErrorNotAVerdict) {
  for (const std::exception* e : {static_cast<const std::exception*>(new std::runtime_error("disk full")),
                                  static_cast<const std::exception*>(new std::logic_error("broken invariant"))}) {
    ::testing::internal::CaptureStderr();
    const int status = report_failure(*e);
    const std::string err = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(status, 70);
    EXPECT_NE(status, 1);  // 1 means "falsified" only
    EXPECT_EQ(err, std::string("relsafe: internal error: ") + e->what() + "\n");
    delete e;
  }
}

}  // namespace
}  // namespace relsafe::cli
