# Multi-host runs over DDS on the project's own hosts: three network namespaces, a bridge, and
# a link that goes down (multi_host.sh). Skipped (77) with the reason where namespaces cannot
# be made (not root, no CAP_NET_ADMIN).
add_test(NAME netns.multi_host
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/multi_host.sh $<TARGET_FILE:hil> ${HIL_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/multi_host)
set_tests_properties(netns.multi_host PROPERTIES LABELS netns SKIP_RETURN_CODE 77 TIMEOUT 400)
