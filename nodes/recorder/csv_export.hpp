#pragma once
/// @file csv_export.hpp
/// CSV export of a recording: one file per channel, one row per message, for spreadsheets,
/// gnuplot and pandas. Columns: log_time_ns (when the recorder received it, CLOCK_REALTIME),
/// publish_time_ns (the writer's source timestamp), seq (the writer's sequence number), then
/// the message's fields flattened: nested objects as a.b, arrays as name[0], name[1], ... (sim
/// time t_ns and tick first when the message has them). Channels whose messages are not JSON
/// objects are exported with one `data` column (hex).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace hil::record {

struct CsvExport {
  std::vector<std::filesystem::path> files;  ///< one per channel with messages, in channel order
  uint64_t rows = 0;
  uint64_t rejected = 0;        ///< messages that were not the JSON their channel says (counted, skipped)
  bool truncated = false;       ///< the recording ends before its footer (a killed recorder)
  uint64_t truncated_at = 0;    ///< [byte] what was exported ends there
  std::string truncation_reason;
};

/// Exports `mcap` into `dir` (created; existing files of the same names are overwritten): file
/// names are the channel topics with '/' as '_' plus ".csv". A truncated recording is exported
/// up to its last complete chunk (see CsvExport::truncated). Throws std::runtime_error naming
/// the file for a recording that cannot be read or a CSV that cannot be written.
CsvExport export_csv(const std::filesystem::path& mcap, const std::filesystem::path& dir);

}  // namespace hil::record
