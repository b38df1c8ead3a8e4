find_package(SQLite3 REQUIRED)
bid_add_gtest(storage_test
  SOURCES
    content_hash_test.cc
    sha256_test.cc
    sqlite_cache_basic_test.cc
    sqlite_cache_failure_test.cc
    sqlite_cache_sharing_test.cc
    sqlite_cache_queue_test.cc
    sqlite_cache_crash_test.cc
  LIBS bid_storage SQLite::SQLite3
  LABELS storage)
