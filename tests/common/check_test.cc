// balance::Argument, Require and RequireValid: the three parts of a core
// error (function, argument, rule) and the what() they compose.
#include <string>

#include <gtest/gtest.h>

#include "core/common/check.h"

namespace balance {
namespace {

struct FakeOptions {
  std::string message;  // what IsValid reports; empty = valid
  bool IsValid(std::string* error) const {
    if (message.empty()) return true;
    *error = message;
    return false;
  }
};

InvalidInput Thrown(const FakeOptions& options, const Argument& argument) {
  try {
    RequireValid(options, "F", argument);
  } catch (const InvalidInput& e) {
    return e;
  }
  ADD_FAILURE() << "no exception for '" << options.message << "'";
  return InvalidInput("none");
}

TEST(ArgumentTest, ComposesElementAndMemberPaths) {
  EXPECT_EQ(Argument("trials", 2).path(), "trials[2]");
  EXPECT_EQ(Argument("trials", 2).Member("data").path(), "trials[2].data");
  EXPECT_EQ(Argument("options").Member("H").Element(0).path(), "options.H[0]");
}

TEST(RequireTest, NamedArgumentKeepsTheThreeParts) {
  try {
    Require(false, "EstimateCr", Argument("trials", 2), "has ", 3, " samples");
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.function(), "EstimateCr");
    EXPECT_EQ(e.argument(), "trials[2]");
    EXPECT_EQ(e.rule(), "has 3 samples");
    EXPECT_STREQ(e.what(), "EstimateCr: trials[2] has 3 samples");
  }
}

TEST(RequireTest, UnnamedFormHasAnEmptyArgument) {
  try {
    Require(false, "F", "the Hamiltonian has ", 2, " eigenvalues");
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.argument(), "");
    EXPECT_EQ(e.rule(), "the Hamiltonian has 2 eigenvalues");
    EXPECT_STREQ(e.what(), "F: the Hamiltonian has 2 eigenvalues");
  }
  EXPECT_NO_THROW(Require(true, "F", Argument("x"), "never"));
}

TEST(RequireValidTest, LeadingFieldBecomesAMemberOfTheArgument) {
  const InvalidInput e = Thrown({"m must be >= 0"}, Argument("options"));
  EXPECT_EQ(e.argument(), "options.m");
  EXPECT_EQ(e.rule(), "must be >= 0");
  EXPECT_STREQ(e.what(), "F: options.m must be >= 0");
  EXPECT_EQ(Thrown({"window.fit_duration_s must be finite"}, "options")
                .argument(),
            "options.window.fit_duration_s");
  EXPECT_EQ(Thrown({"tau must be > 0"}, Argument("plant")).argument(),
            "plant.tau");
}

TEST(RequireValidTest, MessagesNotLedByOneFieldNameTheStructItself) {
  // A list of fields, a pair joined by "and", or an expression: no single
  // member is to blame, so the whole struct is named.
  for (const char* message :
       {"m1, l1 and g must be finite and > 0",
        "tau_min_s and tau_max_s must satisfy 0 <= tau_min_s < tau_max_s",
        "duration_s * sample_rate_hz gives too many output samples",
        "function/parameter/gradient tolerances must be in (0, 1)"}) {
    const InvalidInput e = Thrown({message}, Argument("options"));
    EXPECT_EQ(e.argument(), "options") << message;
    EXPECT_EQ(e.rule(), message);
  }
  EXPECT_NO_THROW(RequireValid(FakeOptions{}, "F"));
}

}  // namespace
}  // namespace balance
