# The image's files without a Docker engine (tests/docker/check_docker_files.py, needs
# /usr/bin/python3 with python3-yaml):
#   docker.files           runtime libraries of the built binaries against the runtime stage's
#                          packages, compose/hosts against the scenario, the build stage's script
#   docker.compose_config  `docker compose config -q` on docker/compose.yaml; skipped (77) where
#                          the docker CLI or its compose plugin is missing
set(check_docker_files ${CMAKE_CURRENT_SOURCE_DIR}/check_docker_files.py)
add_test(NAME docker.files
  COMMAND /usr/bin/python3 ${check_docker_files} ${HIL_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(docker.files PROPERTIES LABELS unit TIMEOUT 120)
add_test(NAME docker.compose_config
  COMMAND /usr/bin/python3 ${check_docker_files} ${HIL_SOURCE_DIR} ${CMAKE_BINARY_DIR}
          --compose-config)
set_tests_properties(docker.compose_config PROPERTIES LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 60)
