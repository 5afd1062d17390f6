# Tests mirror the source tree. Labels: unit, integration, browser, scenario, faults, security,
# netns, vcan.
add_subdirectory(support)
add_subdirectory(bus/can)
add_subdirectory(bus/canopen)
add_subdirectory(bus/dds)
add_subdirectory(nodes)
add_subdirectory(integration)
add_subdirectory(vcan)
add_subdirectory(scenarios)
add_subdirectory(netns)
add_subdirectory(docker)
