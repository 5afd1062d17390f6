# Recorder: the MCAP writer and linear reader (library, tested alone; also used by exporters).
add_library(hil_record STATIC mcap.cpp)
add_library(hil::record ALIAS hil_record)
target_include_directories(hil_record PUBLIC ${HIL_SOURCE_DIR})
hil_set_warnings(hil_record)

# The recorder node: see below.
# The JSON schemas of recorded topics and the CSV export (hil record export, the recorder).
target_sources(hil_record PRIVATE schema.cpp csv_export.cpp)
target_link_libraries(hil_record PUBLIC nlohmann_json::nlohmann_json spdlog::spdlog)

# hil-recorder: every DDS topic and CAN frame of a run into one MCAP file.
add_executable(hil-recorder main.cpp)
target_link_libraries(hil-recorder PRIVATE hil::record hil::bus_dds hil::bus_can CLI11::CLI11)
hil_set_warnings(hil-recorder)
