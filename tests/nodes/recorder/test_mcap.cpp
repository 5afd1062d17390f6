// The MCAP writer and linear reader: round trips, files cut anywhere, a writer killed with SIGKILL,
// corrupted chunks and garbage.
#include "nodes/recorder/mcap.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "tests/support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using hil::record::McapWriter;
using hil::record::read_mcap;

constexpr uint64_t kT0 = 1'700'000'000'000'000'000ULL;  // a realistic epoch log time [ns]
constexpr uint64_t kMs = 1'000'000;

std::string attitude(uint64_t i) {
  return R"({"t_ns":)" + std::to_string(i) + R"(,"q":[1,0,0,)" + std::to_string(i % 7) + "]}";
}

std::string bytes_of(const fs::path& p) { return hil::test::read_text(p); }

void write_bytes(const fs::path& p, std::string_view b) {
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(b.data(), static_cast<std::streamsize>(b.size()));
}

// The message of an exception thrown by f, "" if none.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// Three channels as the recorder has them: DDS topics with a JSON schema, CAN frames, and one
// without schema. Returns their ids.
std::vector<uint16_t> add_channels(McapWriter& w) {
  const uint16_t s1 = w.add_schema("hil.msg.Attitude", "jsonschema", R"({"type":"object"})");
  const uint16_t s2 = w.add_schema("hil.can.Frame", "jsonschema", R"({"type":"object","title":"can"})");
  return {w.add_channel(s1, "/adcs/attitude", "json", {{"qos", "reliable"}, {"node", "adcs"}}),
          w.add_channel(s2, "/can/can0", "json"), w.add_channel(0, "/log", "json")};
}

TEST(McapWriter, RoundTripOfSeveralChannelsWithChunksClosedBySizeAndByFlush) {
  hil::test::TempDir dir;
  const auto path = (dir.path() / "run.mcap").string();
  constexpr uint64_t kN = 900;
  std::vector<std::pair<uint16_t, std::string>> sent;
  {
    McapWriter w(path, "hil", "test");
    w.set_chunk_size(8 * 1024);
    const auto ch = add_channels(w);
    for (uint64_t i = 0; i < kN; ++i) {
      const uint16_t c = ch[i % 3];
      const std::string text = attitude(i);
      // Log times not monotonic within a chunk: statistics must take min and max.
      const uint64_t t = kT0 + i * kMs + ((i % 10 == 5) ? 3 * kMs : 0);
      w.write(c, static_cast<uint32_t>(i / 3), t, t - 1000, text);
      sent.emplace_back(c, text);
      if (i == 100 || i == 101 || i == 500) w.flush();  // 101: a chunk of one message
    }
    EXPECT_EQ(w.statistics().message_count, kN);
    w.close();
    w.close();  // idempotent
  }
  const auto r = read_mcap(path);
  EXPECT_FALSE(r.truncated) << r.truncation_reason;
  EXPECT_EQ(r.profile, "hil");
  EXPECT_EQ(r.library, "test");
  ASSERT_EQ(r.schemas.size(), 2U);
  EXPECT_EQ(r.schemas[0].id, 1);
  EXPECT_EQ(r.schemas[0].name, "hil.msg.Attitude");
  EXPECT_EQ(r.schemas[1].encoding, "jsonschema");
  EXPECT_EQ(r.schemas[1].data, R"({"type":"object","title":"can"})");
  ASSERT_EQ(r.channels.size(), 3U);
  EXPECT_EQ(r.channels[0].id, 1);
  EXPECT_EQ(r.channels[0].topic, "/adcs/attitude");
  EXPECT_EQ(r.channels[0].schema_id, 1);
  EXPECT_EQ(r.channels[0].message_encoding, "json");
  EXPECT_EQ(r.channels[0].metadata.at("qos"), "reliable");
  EXPECT_EQ(r.channels[0].metadata.at("node"), "adcs");
  EXPECT_EQ(r.channels[2].schema_id, 0);
  EXPECT_TRUE(r.channels[2].metadata.empty());

  ASSERT_EQ(r.messages.size(), kN);
  for (uint64_t i = 0; i < kN; ++i) {
    const auto& m = r.messages[i];
    ASSERT_EQ(m.channel_id, sent[i].first) << i;
    ASSERT_EQ(m.text(), sent[i].second) << i;
    ASSERT_EQ(m.sequence, i / 3);
    ASSERT_EQ(m.publish_time_ns, m.log_time_ns - 1000);
  }
  EXPECT_GT(r.chunk_count, 6U);  // ~40 bytes a message, 8 KiB chunks, three flushes

  ASSERT_TRUE(r.statistics.has_value());
  const auto& s = *r.statistics;
  EXPECT_EQ(s.message_count, kN);
  EXPECT_EQ(s.schema_count, 2);
  EXPECT_EQ(s.channel_count, 3U);
  EXPECT_EQ(s.chunk_count, r.chunk_count);
  EXPECT_EQ(r.chunk_index_count, r.chunk_count);
  EXPECT_EQ(s.message_start_time, kT0);
  EXPECT_EQ(s.message_end_time, kT0 + (kN - 1) * kMs);
  EXPECT_EQ(s.channel_message_counts, (std::map<uint16_t, uint64_t>{{1, kN / 3}, {2, kN / 3}, {3, kN / 3}}));
}

TEST(McapWriter, BinaryAndEmptyPayloadsRoundTripAndStreamWithTheirChannel) {
  hil::test::TempDir dir;
  const auto path = (dir.path() / "bin.mcap").string();
  std::vector<std::byte> frame(16);
  for (std::size_t i = 0; i < frame.size(); ++i) frame[i] = static_cast<std::byte>(i * 37);
  {
    McapWriter w(path);
    const uint16_t c = w.add_channel(0, "/can/raw", "application/octet-stream");
    w.write(c, 0, kT0, kT0, frame);
    w.write(c, 1, kT0 + 1, kT0 + 1, std::span<const std::byte>{});
  }  // the destructor closes
  std::vector<std::string> seen;
  const auto info = hil::record::for_each_message(path, [&](const auto& ch, const auto& m) {
    seen.push_back(ch.topic + ":" + std::to_string(m.data.size()));
  });
  EXPECT_FALSE(info.truncated);
  EXPECT_EQ(info.library, "hil-testbed recorder");
  EXPECT_EQ(info.message_count, 2U);
  EXPECT_EQ(seen, (std::vector<std::string>{"/can/raw:16", "/can/raw:0"}));
  const auto r = read_mcap(path);
  ASSERT_EQ(r.messages.size(), 2U);
  EXPECT_EQ(r.messages[0].data, frame);
  EXPECT_TRUE(r.messages[1].data.empty());
}

TEST(McapWriter, MisuseAndIoErrorsAreClearErrors) {
  hil::test::TempDir dir;
  const auto bad = (dir.path() / "no-such-dir" / "x.mcap").string();
  const std::string open_error = error_of([&] { McapWriter w(bad); });
  EXPECT_NE(open_error.find(bad + ": cannot open for writing: No such file or directory"), std::string::npos)
      << open_error;

  const auto path = (dir.path() / "m.mcap").string();
  McapWriter w(path);
  EXPECT_THROW(w.add_channel(1, "/x", "json"), std::invalid_argument);  // no schema 1
  EXPECT_THROW(w.write(1, 0, 0, 0, std::string_view("{}")), std::invalid_argument);
  const uint16_t c = w.add_channel(0, "/x", "json");
  EXPECT_EQ(c, 1);
  w.close();
  EXPECT_THROW(w.write(c, 0, 0, 0, std::string_view("{}")), std::logic_error);

  // Disk full: /dev/full accepts open() and fails every write with ENOSPC.
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const std::string full_error = error_of([] { McapWriter full("/dev/full"); });
  EXPECT_NE(full_error.find("/dev/full: write failed: No space left on device"), std::string::npos) << full_error;
}

// A file with flush points: the byte offset after each flush and the messages flushed by then.
struct Flushed {
  std::string path;
  std::vector<std::pair<uint64_t, std::size_t>> points;  // (end offset, messages)
  uint64_t header_end = 0;
  uint64_t size = 0;
};

Flushed write_with_flushes(const fs::path& dir) {
  Flushed f;
  f.path = (dir / "flushed.mcap").string();
  McapWriter w(f.path);
  f.header_end = w.bytes_written();
  w.set_chunk_size(1 << 20);  // chunks close only on flush here
  const auto ch = add_channels(w);
  std::size_t n = 0;
  for (int chunk = 0; chunk < 4; ++chunk) {
    for (int i = 0; i < 25; ++i, ++n) w.write(ch[n % 3], 0, kT0 + n * kMs, kT0 + n * kMs, attitude(n));
    w.flush();
    f.points.emplace_back(w.bytes_written(), n);
  }
  w.close();
  f.size = fs::file_size(f.path);
  return f;
}

TEST(McapReader, ACopyCutAnywhereReadsTheCompleteChunksAndSaysTruncated) {
  hil::test::TempDir dir;
  const auto f = write_with_flushes(dir.path());
  const std::string whole = bytes_of(f.path);
  ASSERT_EQ(whole.size(), f.size);
  const auto [after1, n1] = f.points[0];
  const auto [after2, n2] = f.points[1];
  const auto [after4, n4] = f.points[3];

  struct Cut {
    uint64_t at;
    std::size_t messages;
    const char* where;
  };
  const std::vector<Cut> cuts{
      {0, 0, "empty file"},
      {5, 0, "inside the leading magic"},
      {8, 0, "right after the magic"},
      {14, 0, "inside the Header"},
      {f.header_end, 0, "right after the Header"},
      {f.header_end + 30, 0, "inside the first chunk"},
      {after1 - 5, n1, "inside the first chunk's message indexes"},
      {after1, n1, "right after the first flush"},
      {after1 + 4, n1, "inside a record header"},
      {(after1 + after2) / 2, n1, "inside the second chunk"},
      {after2, n2, "right after the second flush"},
      {after4 + 3, n4, "inside DataEnd"},
      {f.size - 40, n4, "inside the summary"},
      {f.size - 8, n4, "closing magic missing"},
      {f.size - 1, n4, "inside the closing magic"},
  };
  for (const auto& c : cuts) {
    const auto cut_path = (dir.path() / "cut.mcap").string();
    write_bytes(cut_path, std::string_view(whole).substr(0, c.at));
    const auto r = read_mcap(cut_path);
    EXPECT_TRUE(r.truncated) << c.where;
    EXPECT_LE(r.truncated_at, c.at) << c.where;
    EXPECT_FALSE(r.truncation_reason.empty()) << c.where;
    EXPECT_EQ(r.messages.size(), c.messages) << c.where << " (cut at " << c.at << "): " << r.truncation_reason;
    for (std::size_t i = 0; i < r.messages.size(); ++i) ASSERT_EQ(r.messages[i].text(), attitude(i)) << c.where;
    if (c.messages > 0) {
      EXPECT_EQ(r.channels.size(), 3U) << c.where;
    }
    EXPECT_FALSE(r.statistics.has_value() && c.at < after4) << c.where;
  }
  EXPECT_FALSE(read_mcap(f.path).truncated);
}

// What the recorder promises: killed with SIGKILL, the file holds everything up to its last flush.
TEST(McapWriter, AWriterKilledWithSigkillLeavesEveryFlushedMessageReadable) {
  hil::test::TempDir dir;
  const auto path = (dir.path() / "killed.mcap").string();
  constexpr int kFlushed = 60;
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    try {
      McapWriter w(path);
      const auto ch = add_channels(w);
      for (uint64_t i = 0; i < kFlushed; ++i) w.write(ch[i % 3], 0, kT0 + i, kT0 + i, attitude(i));
      w.flush();
      // More messages and a new channel after the flush, never flushed.
      const uint16_t late = w.add_channel(0, "/late", "json");
      for (uint64_t i = kFlushed; i < kFlushed + 40; ++i) w.write(late, 0, kT0 + i, kT0 + i, attitude(i));
      raise(SIGKILL);
    } catch (...) {
    }
    _exit(3);
  }
  int st = 0;
  ASSERT_EQ(waitpid(pid, &st, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(st)) << "child exited with " << WEXITSTATUS(st);
  EXPECT_EQ(WTERMSIG(st), SIGKILL);

  const auto r = read_mcap(path);
  EXPECT_TRUE(r.truncated);
  EXPECT_EQ(r.truncated_at, fs::file_size(path));  // nothing half-written: it ends at the flush
  EXPECT_NE(r.truncation_reason.find("without a Footer"), std::string::npos) << r.truncation_reason;
  EXPECT_EQ(r.channels.size(), 3U);
  ASSERT_EQ(r.messages.size(), static_cast<std::size_t>(kFlushed));
  for (std::size_t i = 0; i < r.messages.size(); ++i) EXPECT_EQ(r.messages[i].text(), attitude(i));
}

TEST(McapReader, ACorruptedChunkIsAnErrorNamingTheChunkOffset) {
  hil::test::TempDir dir;
  const auto f = write_with_flushes(dir.path());
  std::string b = bytes_of(f.path);
  // The second chunk starts right after the first flush; damage a byte inside its records (its
  // record header is 9 bytes and its fixed fields 40 more).
  const uint64_t chunk2 = f.points[0].first;
  b[chunk2 + 9 + 40 + 100] = static_cast<char>(b[chunk2 + 9 + 40 + 100] ^ 0x10);
  write_bytes(f.path, b);
  const std::string e = error_of([&] { (void)read_mcap(f.path); });
  EXPECT_NE(e.find(f.path + ": chunk at byte " + std::to_string(chunk2) + ": CRC mismatch"), std::string::npos)
      << e;
}

TEST(McapReader, GarbageAndNonMcapFilesAreClearErrorsNeverCrashes) {
  hil::test::TempDir dir;
  const auto missing = (dir.path() / "missing.mcap").string();
  EXPECT_NE(error_of([&] { (void)read_mcap(missing); }).find(missing + ": cannot open"), std::string::npos);

  const auto text = dir.write("notes.txt", "this is not an MCAP file at all\n").string();
  EXPECT_NE(error_of([&] { (void)read_mcap(text); }).find(text + ": not an MCAP file: bad leading magic"),
            std::string::npos);

  std::mt19937 rng(12345);
  auto random_bytes = [&](std::size_t n) {
    std::string s(n, '\0');
    for (auto& c : s) c = static_cast<char>(rng() & 0xFFU);
    return s;
  };
  const auto path = (dir.path() / "garbage.mcap").string();
  write_bytes(path, random_bytes(4096));
  EXPECT_NE(error_of([&] { (void)read_mcap(path); }).find("not an MCAP file"), std::string::npos);

  // The magic, then garbage: an error or a truncated file, never a crash or a huge allocation.
  const std::string magic("\x89MCAP0\r\n", 8);
  for (int i = 0; i < 200; ++i) {
    write_bytes(path, magic + random_bytes(rng() % 300));
    try {
      EXPECT_TRUE(read_mcap(path).truncated);
    } catch (const std::runtime_error&) {
    }
  }
  // A valid file with random bytes changed: errors, truncation or (in unchecked fields) a file
  // that still reads; never a crash.
  const auto f = write_with_flushes(dir.path());
  const std::string good = bytes_of(f.path);
  int errors = 0;
  for (int i = 0; i < 300; ++i) {
    std::string b = good;
    for (int k = 0; k < 3; ++k) b[rng() % b.size()] = static_cast<char>(rng() & 0xFFU);
    write_bytes(path, b);
    try {
      (void)read_mcap(path);
    } catch (const std::runtime_error&) {
      ++errors;
    }
  }
  EXPECT_GT(errors, 0);
}

}  // namespace
