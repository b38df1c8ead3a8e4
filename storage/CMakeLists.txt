# bid_storage: the SQLite result cache behind the small ResultCache interface,
# plus the hashes: XXH3-128 for the server's cache keys (header-only xxHash,
# Debian libxxhash-dev), SHA-256 for the stored values' digests.
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED)
find_path(XXHASH_INCLUDE_DIR xxhash.h REQUIRED)

add_library(bid_storage
  cache_file.cc
  content_hash.cc
  disabled_cache.cc
  sha256.cc
  sqlite_cache.cc
  sqlite_cache_options.cc
  sqlite_connection.cc
  sqlite_reader.cc
  sqlite_schema.cc
  sqlite_writer.cc
  write_queue.cc)
target_include_directories(bid_storage PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(bid_storage PRIVATE ${XXHASH_INCLUDE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(bid_storage PUBLIC SQLite::SQLite3 Threads::Threads PRIVATE OpenSSL::Crypto)
