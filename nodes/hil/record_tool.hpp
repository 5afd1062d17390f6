#pragma once
/// @file record_tool.hpp
/// `hil record info|export`: a run's recording (OUT/recording.mcap, written by hil-recorder)
/// looked at and exported, whether the recorder closed it or was killed (a file cut at its
/// last flush reads up to there).
#include <filesystem>
#include <iosfwd>

namespace hil::launcher {

/// A recording, or a `hil run` out dir holding recording.mcap.
std::filesystem::path recording_path(const std::filesystem::path& file_or_run_dir);

/// `hil record info FILE|RUN_DIR`: the channels with their message counts and time spans, and
/// whether the file was closed or cut short. Exit 0 readable (closed or cut short), 2 not
/// readable (no file, not MCAP, damaged inside a complete record).
int record_info(const std::filesystem::path& file, std::ostream& out, std::ostream& err);

/// `hil record export FILE|RUN_DIR --out DIR`: one CSV per channel (csv_export.hpp). Exit 0
/// exported, 2 not readable or DIR not writable.
int record_export(const std::filesystem::path& file, const std::filesystem::path& dir, std::ostream& out,
                  std::ostream& err);

}  // namespace hil::launcher
