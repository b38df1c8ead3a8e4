# bid_storage: the SQLite result cache behind the small ResultCache interface,
# plus the SHA-256 helper the server uses for cache keys.
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED)

add_library(bid_storage
  cache_file.cc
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
find_package(Threads REQUIRED)
target_link_libraries(bid_storage PUBLIC SQLite::SQLite3 Threads::Threads PRIVATE OpenSSL::Crypto)
