// Writes the sample recordings that tests/js/mcap_check.mjs (the reference reader, @mcap/core)
// reads in the CTest test mcap_reference_reader: OUT_DIR/complete.mcap, a closed file, and
// OUT_DIR/truncated.mcap, its copy cut in the middle of a chunk as a killed writer leaves it.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#include "nodes/recorder/mcap.hpp"

namespace {

constexpr uint64_t kT0 = 1'700'000'000'000'000'000ULL;
constexpr uint64_t kMs = 1'000'000;

// Messages per topic before the cut (flushed) and after it: expected by mcap_check.cmake.
constexpr int kFlushed = 40;
constexpr int kMore = 20;

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  try {
    const std::filesystem::path dir = argv[1];
    std::filesystem::create_directories(dir);
    const auto complete = (dir / "complete.mcap").string();
    uint64_t cut = 0;
    {
      hil::record::McapWriter w(complete, "hil", "hil-testbed mcap_sample");
      w.set_chunk_size(2048);  // several chunks closed by size, too
      const uint16_t s = w.add_schema("hil.msg.Attitude", "jsonschema",
                                      R"({"type":"object","properties":{"t_ns":{"type":"integer"}}})");
      const uint16_t att = w.add_channel(s, "/adcs/attitude", "json", {{"node", "adcs"}});
      const uint16_t can = w.add_channel(w.add_schema("hil.can.Frame", "jsonschema", R"({"type":"object"})"),
                                         "/can/can0", "json");
      auto write = [&](int i) {
        const uint64_t t = kT0 + static_cast<uint64_t>(i) * 10 * kMs;
        const auto seq = static_cast<uint32_t>(i);
        w.write(att, seq, t, t, R"({"t_ns":)" + std::to_string(i) + R"(,"q":[1,0,0,0]})");
        w.write(can, seq, t + kMs, t + kMs, R"({"id":291,"dlc":2,"data":"DEAD","n":)" + std::to_string(i) + "}");
      };
      int i = 0;
      for (; i < kFlushed; ++i) write(i);
      w.flush();
      const uint64_t flushed = w.bytes_written();
      w.set_chunk_size(hil::record::McapWriter::kDefaultChunkSize);
      for (; i < kFlushed + kMore; ++i) write(i);
      w.flush();
      cut = (flushed + w.bytes_written()) / 2;  // inside the last chunk
    }
    const auto truncated = dir / "truncated.mcap";
    std::filesystem::copy_file(complete, truncated, std::filesystem::copy_options::overwrite_existing);
    std::filesystem::resize_file(truncated, cut);
    std::printf("%s\n%s\n", complete.c_str(), truncated.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mcap_sample: %s\n", e.what());
    return 1;
  }
}
