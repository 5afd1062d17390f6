#pragma once
// A small MCAP writer and a linear MCAP reader, for the recorder node and its exporters.
//
// MCAP (https://mcap.dev/spec, format major version 0, magic "\x89MCAP0\r\n") is a container for
// timestamped pub/sub messages: <Magic><Header><Data section>[<Summary>][<Summary Offsets>]
// <Footer><Magic>, every record being <opcode u8><content length u64><content>, little-endian.
// Records written here: Header, Schema, Channel, Message, Chunk (compression "" only),
// MessageIndex, DataEnd, Statistics, ChunkIndex, SummaryOffset, Footer. Attachments, Metadata and
// compression are not used. The reader also accepts Messages outside chunks and skips records it
// does not need (unknown opcodes included), as the spec asks of readers.
//
// Hand-written because Debian 12 packages no MCAP library (the reference one, foxglove/mcap, is
// not in Debian and wants lz4/zstd); what the recorder needs is a few hundred lines. The reference
// reader (@mcap/core, tests/js/mcap_check.mjs) checks files written here in CTest.
//
// Crash safety: the writer only appends. Schema and Channel records go into the chunk being
// built, before the first message that uses them; a completed chunk is written whole with its
// MessageIndex records and handed to the kernel (fflush). So a process killed at any moment
// leaves a file whose complete chunks are readable by read_mcap() (truncated = true, no footer).
//
// Not for the real-time path: write() appends to a growing buffer and may do file I/O.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace hil::record {

/// The summary's Statistics record (attachment and metadata counts are always 0 here).
struct McapStatistics {
  uint64_t message_count = 0;
  uint16_t schema_count = 0;
  uint32_t channel_count = 0;
  uint32_t chunk_count = 0;
  uint64_t message_start_time = 0;  ///< smallest log time [ns], 0 without messages
  uint64_t message_end_time = 0;    ///< largest log time [ns], 0 without messages
  std::map<uint16_t, uint64_t> channel_message_counts;
};

/// Writes one MCAP file, append-only. Not thread-safe: one writer thread.
class McapWriter {
 public:
  /// Chunk size at which a chunk is closed automatically [bytes of uncompressed records].
  static constexpr std::size_t kDefaultChunkSize = std::size_t{1} << 20;

  /// Creates (truncates) `path` and writes the magic and the Header record. Throws
  /// std::runtime_error("PATH: cannot open for writing: STRERROR") on failure.
  explicit McapWriter(const std::string& path, std::string profile = "",
                      std::string library = "hil-testbed recorder");
  /// close(), errors swallowed (call close() to see them).
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// Sets the size at which the current chunk is closed (applies from the next message).
  void set_chunk_size(std::size_t bytes) noexcept { chunk_size_ = bytes; }
  [[nodiscard]] std::size_t chunk_size() const noexcept { return chunk_size_; }

  /// Registers a schema; ids are 1, 2, ... (0 means "no schema" in add_channel()).
  /// For this project: encoding "jsonschema", data the JSON Schema text.
  uint16_t add_schema(std::string_view name, std::string_view encoding, std::string_view data);

  /// Registers a channel; ids are 1, 2, .... `schema_id` is 0 or an id from add_schema()
  /// (std::invalid_argument otherwise). For this project: message_encoding "json".
  uint16_t add_channel(uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                       const std::map<std::string, std::string>& metadata = {});

  /// Appends one message to the current chunk (copied once, into the chunk buffer); closes the
  /// chunk when it reaches chunk_size(). std::invalid_argument for an unknown channel,
  /// std::logic_error after close(), std::runtime_error("PATH: write failed: STRERROR") on an I/O
  /// error (disk full); after one the file is closed as it is and every later call throws.
  void write(uint16_t channel, uint32_t sequence, uint64_t log_time_ns, uint64_t publish_time_ns,
             std::span<const std::byte> data);
  void write(uint16_t channel, uint32_t sequence, uint64_t log_time_ns, uint64_t publish_time_ns,
             std::string_view data);

  /// Writes the current chunk (if any message is in it) with its message indexes and fflush()es:
  /// once this returns, every message written so far survives a SIGKILL of the process.
  void flush();

  /// flush(), then DataEnd, the summary (Schemas, Channels, Statistics, ChunkIndexes), the
  /// SummaryOffsets, the Footer and the closing magic; closes the file. Idempotent.
  void close();

  [[nodiscard]] const std::string& path() const noexcept { return path_; }
  /// Counts so far (messages still in the open chunk included; chunk_count: chunks written).
  [[nodiscard]] const McapStatistics& statistics() const noexcept { return stats_; }
  /// Bytes handed to stdio so far (the current chunk not included).
  [[nodiscard]] uint64_t bytes_written() const noexcept { return offset_; }

 private:
  struct ChunkIndexEntry {
    uint64_t start_time, end_time, chunk_offset, chunk_length, index_length, records_size;
    std::vector<std::pair<uint16_t, uint64_t>> index_offsets;  // channel -> MessageIndex offset
  };

  void put(const void* p, std::size_t n);  // to the file, counted in offset_
  void close_chunk();                      // writes the chunk if it holds records
  void sync();                             // fflush, with the error check
  [[noreturn]] void fail_io();             // closes the file, marks the writer broken, throws
  void check_open(const char* what) const;

  std::string path_;
  std::FILE* file_ = nullptr;
  bool broken_ = false;
  uint64_t offset_ = 0;
  std::size_t chunk_size_ = kDefaultChunkSize;

  std::vector<std::byte> chunk_;  // serialized records of the open chunk
  uint64_t chunk_messages_ = 0;
  uint64_t chunk_start_ = 0, chunk_end_ = 0;
  // Per channel (index = id - 1): (log time, offset in chunk_) of this chunk's messages.
  std::vector<std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;

  std::vector<std::vector<std::byte>> schema_records_, channel_records_;  // for the summary
  std::vector<ChunkIndexEntry> chunks_;
  McapStatistics stats_;
};

struct McapSchema {
  uint16_t id = 0;
  std::string name;
  std::string encoding;
  std::string data;
};

struct McapChannel {
  uint16_t id = 0;
  uint16_t schema_id = 0;  ///< 0: none
  std::string topic;
  std::string message_encoding;
  std::map<std::string, std::string> metadata;
};

/// A message as for_each_message() hands it over: `data` points into the reader's buffer and is
/// valid during the callback only.
struct McapMessageView {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time_ns = 0;
  uint64_t publish_time_ns = 0;
  std::span<const std::byte> data;
  [[nodiscard]] std::string_view text() const noexcept {
    return {reinterpret_cast<const char*>(data.data()), data.size()};
  }
};

/// An owned message (read_mcap()).
struct McapMessage {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time_ns = 0;
  uint64_t publish_time_ns = 0;
  std::vector<std::byte> data;
  [[nodiscard]] std::string_view text() const noexcept {
    return {reinterpret_cast<const char*>(data.data()), data.size()};
  }
};

/// Everything but the messages, in file order.
struct McapInfo {
  std::string profile, library;  ///< from the Header
  std::vector<McapSchema> schemas;
  std::vector<McapChannel> channels;
  uint64_t message_count = 0;  ///< messages read
  uint64_t chunk_count = 0;    ///< chunks read in the data section
  /// From the summary section (only in a complete file).
  std::optional<McapStatistics> statistics;
  uint64_t chunk_index_count = 0;  ///< ChunkIndex records in the summary
  /// True when the file ends before its Footer and closing magic (a killed writer): everything
  /// before `truncated_at` was read, the rest (an incomplete record, or nothing) was not.
  bool truncated = false;
  uint64_t truncated_at = 0;  ///< byte offset of the first unread byte
  std::string truncation_reason;

  /// The channel with this id, nullptr if none.
  [[nodiscard]] const McapChannel* channel(uint16_t id) const noexcept;
  [[nodiscard]] const McapSchema* schema(uint16_t id) const noexcept;
};

struct McapContent : McapInfo {
  std::vector<McapMessage> messages;  ///< in file order
};

/// Called for every message in file order, with its channel.
using McapMessageCallback = std::function<void(const McapChannel&, const McapMessageView&)>;

/// Reads `path` linearly from the start, validating the magic, record lengths and chunk CRCs, and
/// calls `on_message` for each message; holds one record (at most a chunk) in memory at a time.
/// A file cut anywhere is not an error (see McapInfo::truncated). Throws std::runtime_error
/// "PATH: ..." when the file cannot be read, is not MCAP ("bad magic"), or is damaged inside a
/// complete record: "PATH: chunk at byte N: CRC mismatch (...)", "PATH: Channel record at byte
/// N: ...", a message on an undeclared channel, a compressed chunk.
McapInfo for_each_message(const std::string& path, const McapMessageCallback& on_message);

/// for_each_message() collecting the messages.
[[nodiscard]] McapContent read_mcap(const std::string& path);

/// CRC-32 (ISO-HDLC, as zlib's crc32()) of `data`, continuing from `crc` (0 to start).
[[nodiscard]] uint32_t crc32(std::span<const std::byte> data, uint32_t crc = 0) noexcept;

}  // namespace hil::record
