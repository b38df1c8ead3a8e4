// A test suite sharing one real balance-id-server (free loopback ports, a
// cache in a temp dir) across its tests: started once per suite.
#pragma once

#include <gtest/gtest.h>

#include "tests/clients/process_util.h"
#include "tests/clients/reader_test_util.h"

namespace balance::clients::testing {

class SharedServerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    server_ = new ServerProcess(dir_->Path(""));
  }
  static void TearDownTestSuite() {
    delete server_;
    delete dir_;
    server_ = nullptr;
    dir_ = nullptr;
  }
  void SetUp() override { ASSERT_TRUE(server_->up()) << "balance-id-server did not start"; }
  static inline TempDir* dir_ = nullptr;
  static inline ServerProcess* server_ = nullptr;
};

}  // namespace balance::clients::testing
