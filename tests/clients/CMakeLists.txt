# balance-id client tests: readers against independent parses (and the real
# BDS / Xsens files when ../shared/data is there), manifest and journal, and
# the balance-id binary against the real balance-id-server on loopback.
if(NOT TARGET bid_clients)
  return()
endif()
find_package(nlohmann_json REQUIRED)
set(bid_shared_data "${CMAKE_SOURCE_DIR}/../shared/data")

bid_add_gtest(clients_readers_test
  SOURCES recording_reader_test.cc delimited_table_test.cc manifest_test.cc
  LIBS bid_clients
  LABELS clients)
if(TARGET clients_readers_test)
  target_compile_definitions(clients_readers_test PRIVATE BID_SHARED_DATA="${bid_shared_data}")
endif()

if(TARGET balance-id-server)
  foreach(suite cli cohort)
    bid_add_gtest(clients_${suite}_test
      SOURCES ${suite}_test.cc
      LIBS nlohmann_json::nlohmann_json
      LABELS "clients;e2e")
    if(TARGET clients_${suite}_test)
      target_include_directories(clients_${suite}_test PRIVATE ${PROJECT_SOURCE_DIR})
      target_compile_definitions(clients_${suite}_test PRIVATE
        BALANCE_ID_BIN="$<TARGET_FILE:balance-id>"
        BALANCE_ID_SERVER_BIN="$<TARGET_FILE:balance-id-server>")
      add_dependencies(clients_${suite}_test balance-id balance-id-server)
    endif()
  endforeach()
endif()

# assess / imu / report end to end (the charts: tests/plot).
if(TARGET balance-id-server)
  foreach(suite assess report)
    bid_add_gtest(clients_${suite}_test
      SOURCES ${suite}_test.cc
      LIBS nlohmann_json::nlohmann_json
      LABELS "clients;e2e")
    if(TARGET clients_${suite}_test)
      target_include_directories(clients_${suite}_test PRIVATE ${PROJECT_SOURCE_DIR})
      target_compile_definitions(clients_${suite}_test PRIVATE
        BALANCE_ID_BIN="$<TARGET_FILE:balance-id>"
        BALANCE_ID_SERVER_BIN="$<TARGET_FILE:balance-id-server>"
        BID_SHARED_DATA="${bid_shared_data}"
        PNG_INK_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/png_ink.py")
      add_dependencies(clients_${suite}_test balance-id balance-id-server)
    endif()
  endforeach()
endif()
if(TARGET balance-id-server AND TARGET bid_imu)
  bid_add_gtest(clients_assess_dip_test
    SOURCES assess_dip_test.cc
    LIBS bid_imu nlohmann_json::nlohmann_json
    LABELS "clients;e2e")
  if(TARGET clients_assess_dip_test)
    target_include_directories(clients_assess_dip_test PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_definitions(clients_assess_dip_test PRIVATE
      BALANCE_ID_BIN="$<TARGET_FILE:balance-id>"
      BALANCE_ID_SERVER_BIN="$<TARGET_FILE:balance-id-server>")
    add_dependencies(clients_assess_dip_test balance-id balance-id-server)
  endif()
endif()
