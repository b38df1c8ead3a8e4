# End-to-end smoke test against the real server on free loopback ports:
# scripts/grpcurl-smoke.sh (reflection, health, identify) and, when built,
# the balance-id client (identify over gRPC and REST, cohort with resume).
if(TARGET balance-id-server)
  set(smoke_clients "")
  if(TARGET balance-id)
    set(smoke_clients $<TARGET_FILE:balance-id>)
  endif()
  add_test(NAME smoke.grpcurl_and_clients
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_smoke.sh
      ${PROJECT_SOURCE_DIR} $<TARGET_FILE:balance-id-server> ${smoke_clients})
  set_tests_properties(smoke.grpcurl_and_clients PROPERTIES
    LABELS "smoke;e2e" TIMEOUT 180)
endif()
