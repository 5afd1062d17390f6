#include "nodes/recorder/csv_export.hpp"

#include <spdlog/spdlog.h>

#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "nodes/recorder/hex.hpp"
#include "nodes/recorder/mcap.hpp"

namespace hil::record {

namespace {

void flatten(const nlohmann::json& v, const std::string& prefix, std::vector<std::pair<std::string, std::string>>& out) {
  if (v.is_object()) {
    for (const auto& [k, x] : v.items()) flatten(x, prefix.empty() ? k : prefix + "." + k, out);
  } else if (v.is_array()) {
    for (std::size_t i = 0; i < v.size(); ++i) flatten(v[i], prefix + "[" + std::to_string(i) + "]", out);
  } else if (v.is_string()) {
    out.emplace_back(prefix, v.get<std::string>());
  } else if (v.is_null()) {
    out.emplace_back(prefix, "");
  } else {
    out.emplace_back(prefix, v.dump());
  }
}

// A CSV field: quoted when it holds a separator, a quote or a line break.
std::string field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q.push_back('"');
    q.push_back(c);
  }
  q.push_back('"');
  return q;
}

struct Sheet {
  std::filesystem::path path;
  std::ofstream out;
  std::vector<std::string> columns;  // the fields, from the first message
  std::map<std::string, std::size_t> index;
  bool json = true;
};

}  // namespace

CsvExport export_csv(const std::filesystem::path& mcap, const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create: " + ec.message());
  CsvExport result;
  std::map<uint16_t, std::unique_ptr<Sheet>> sheets;
  std::vector<std::pair<std::string, std::string>> row;
  auto open = [&](const McapChannel& ch, const McapMessageView& m) -> Sheet& {
    auto& s = sheets[ch.id];
    if (s) return *s;
    s = std::make_unique<Sheet>();
    std::string name = ch.topic;
    for (char& c : name) {
      if (c == '/' || c == '\\' || c == ' ') c = '_';
    }
    s->path = dir / (name + ".csv");
    s->out.open(s->path, std::ios::trunc);
    if (!s->out) throw std::runtime_error(s->path.string() + ": cannot write");
    s->json = ch.message_encoding == "json";
    std::vector<std::pair<std::string, std::string>> first;
    if (s->json) {
      try {
        flatten(nlohmann::json::parse(m.text()), "", first);
      } catch (const nlohmann::json::exception&) {
        s->json = false;
      }
    }
    if (s->json) {
      // Sim time and tick first: what a reader of the table looks for.
      for (const char* lead : {"t_ns", "tick"}) {
        for (const auto& [k, v] : first) {
          if (k == lead) s->columns.push_back(k);
        }
      }
      for (const auto& [k, v] : first) {
        if (k != "t_ns" && k != "tick") s->columns.push_back(k);
      }
    } else {
      s->columns = {"data"};
    }
    s->out << "log_time_ns,publish_time_ns,seq";
    for (std::size_t i = 0; i < s->columns.size(); ++i) {
      s->index[s->columns[i]] = i;
      s->out << ',' << field(s->columns[i]);
    }
    s->out << '\n';
    result.files.push_back(s->path);
    return *s;
  };
  std::vector<std::string> cells;
  const McapInfo info = for_each_message(mcap.string(), [&](const McapChannel& ch, const McapMessageView& m) {
    Sheet& s = open(ch, m);
    cells.assign(s.columns.size(), "");
    if (s.json) {
      row.clear();
      try {
        flatten(nlohmann::json::parse(m.text()), "", row);
      } catch (const nlohmann::json::exception& e) {
        if (result.rejected++ == 0) spdlog::warn("{}: channel {}: a message is not JSON ({}); skipped", mcap.string(), ch.topic, e.what());
        return;
      }
      for (auto& [k, v] : row) {
        if (auto it = s.index.find(k); it != s.index.end()) cells[it->second] = std::move(v);
      }
    } else {
      cells[0] = hex(m.data.data(), m.data.size());
    }
    s.out << m.log_time_ns << ',' << m.publish_time_ns << ',' << m.sequence;
    for (const auto& c : cells) s.out << ',' << field(c);
    s.out << '\n';
    ++result.rows;
  });
  for (auto& [id, s] : sheets) {
    s->out.close();
    if (!s->out) throw std::runtime_error(s->path.string() + ": write failed");
  }
  result.truncated = info.truncated;
  result.truncated_at = info.truncated_at;
  result.truncation_reason = info.truncation_reason;
  return result;
}

}  // namespace hil::record
