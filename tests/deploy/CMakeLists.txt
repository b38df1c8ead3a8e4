# Deployment tests (label `deploy`), no containers:
#  - deploy.manifests: Dockerfile, compose and Kubernetes files agree with
#    `balance-id-server --help` (flags, ports, probe paths, grace period);
#  - deploy.multi_replica_lb: three server processes behind a real nginx
#    rendered from the compose file's template, one killed mid-cohort.
if(NOT TARGET balance-id-server)
  return()
endif()
add_test(NAME deploy.manifests
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_manifests.py
    ${PROJECT_SOURCE_DIR} $<TARGET_FILE:balance-id-server>)
set_tests_properties(deploy.manifests PROPERTIES LABELS "deploy" TIMEOUT 60)
if(TARGET balance-id)
  add_test(NAME deploy.multi_replica_lb
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/multi_replica_lb.sh
      ${PROJECT_SOURCE_DIR} $<TARGET_FILE:balance-id-server> $<TARGET_FILE:balance-id>)
  # Exit 77 = nginx not installed (scripts/install-deps.sh installs it).
  set_tests_properties(deploy.multi_replica_lb PROPERTIES
    LABELS "deploy;e2e" TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()
