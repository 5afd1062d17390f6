#include "nodes/hil/record_tool.hpp"

#include <fmt/format.h>

#include <map>
#include <ostream>
#include <stdexcept>

#include "nodes/recorder/csv_export.hpp"
#include "nodes/recorder/mcap.hpp"

namespace hil::launcher {

std::filesystem::path recording_path(const std::filesystem::path& p) {
  std::error_code ec;
  if (std::filesystem::is_directory(p, ec)) return p / "recording.mcap";
  return p;
}

int record_info(const std::filesystem::path& file, std::ostream& out, std::ostream& err) {
  const auto path = recording_path(file);
  struct Span {
    uint64_t count = 0, first = 0, last = 0;
  };
  std::map<uint16_t, Span> spans;
  record::McapInfo info;
  try {
    info = record::for_each_message(path.string(), [&](const record::McapChannel& ch, const record::McapMessageView& m) {
      Span& s = spans[ch.id];
      if (s.count++ == 0) s.first = m.log_time_ns;
      s.last = m.log_time_ns;
    });
  } catch (const std::exception& e) {
    err << "hil record info: " << e.what() << '\n';
    return 2;
  }
  out << path.string() << ": " << info.message_count << " messages on " << info.channels.size() << " channels, "
      << info.chunk_count << " chunks (" << (info.library.empty() ? "?" : info.library) << ")\n";
  if (info.truncated) {
    out << fmt::format("  cut short at byte {} ({}): read up to the writer's last flush\n", info.truncated_at,
                       info.truncation_reason);
  } else {
    out << "  closed: summary and footer present\n";
  }
  out << fmt::format("  {:<20} {:>9} {:>9}  {}\n", "channel", "messages", "span [s]", "encoding");
  for (const auto& ch : info.channels) {
    const Span s = spans.count(ch.id) != 0 ? spans[ch.id] : Span{};
    const double span_s = s.count > 1 ? static_cast<double>(s.last - s.first) * 1e-9 : 0.0;
    out << fmt::format("  {:<20} {:>9} {:>9.2f}  {}\n", ch.topic, s.count, span_s, ch.message_encoding);
  }
  return 0;
}

int record_export(const std::filesystem::path& file, const std::filesystem::path& dir, std::ostream& out,
                  std::ostream& err) {
  const auto path = recording_path(file);
  record::CsvExport x;
  try {
    x = record::export_csv(path, dir);
  } catch (const std::exception& e) {
    err << "hil record export: " << e.what() << '\n';
    return 2;
  }
  out << fmt::format("{}: {} rows into {} CSV files in {}\n", path.string(), x.rows, x.files.size(), dir.string());
  if (x.truncated) {
    out << fmt::format("  the recording is cut short at byte {} ({}): exported up to its last flush\n", x.truncated_at,
                       x.truncation_reason);
  }
  if (x.rejected > 0) out << fmt::format("  {} messages were not the JSON their channel says: skipped\n", x.rejected);
  for (const auto& f : x.files) out << "  " << f.string() << '\n';
  return 0;
}

}  // namespace hil::launcher
