#include "nodes/recorder/mcap.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace hil::record {

namespace {

// Record opcodes (spec, "Records").
enum Op : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0b,
  kSummaryOffset = 0x0e,
  kDataEnd = 0x0f,
};

constexpr std::array<uint8_t, 8> kMagic{0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
constexpr std::size_t kRecordHeader = 1 + 8;       // opcode, content length
constexpr std::size_t kMessagePrefix = 2 + 4 + 8 + 8;  // channel, sequence, log and publish time
// Chunk content before its records: start and end time, uncompressed size, CRC, compression ""
// (u32 length 0), records length.
constexpr std::size_t kChunkPrefix = 8 + 8 + 8 + 4 + 4 + 8;

const char* op_name(uint8_t op) {
  switch (op) {
    case kHeader: return "Header";
    case kFooter: return "Footer";
    case kSchema: return "Schema";
    case kChannel: return "Channel";
    case kMessage: return "Message";
    case kChunk: return "Chunk";
    case kMessageIndex: return "MessageIndex";
    case kChunkIndex: return "ChunkIndex";
    case 0x09: return "Attachment";
    case 0x0a: return "AttachmentIndex";
    case kStatistics: return "Statistics";
    case 0x0c: return "Metadata";
    case 0x0d: return "MetadataIndex";
    case kSummaryOffset: return "SummaryOffset";
    case kDataEnd: return "DataEnd";
    default: return "unknown";
  }
}

constexpr std::array<uint32_t, 256> make_crc_table() {
  std::array<uint32_t, 256> t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1U) != 0 ? 0xEDB88320U ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}
constexpr auto kCrcTable = make_crc_table();

// Little-endian serialization into a byte buffer (the spec's primitive types).
class Out {
 public:
  explicit Out(std::vector<std::byte>& b) : b_(b) {}
  void u8(uint8_t v) { b_.push_back(std::byte{v}); }
  void u16(uint16_t v) { le(v, 2); }
  void u32(uint32_t v) { le(v, 4); }
  void u64(uint64_t v) { le(v, 8); }
  void bytes(const void* p, std::size_t n) {
    const auto* s = static_cast<const std::byte*>(p);
    b_.insert(b_.end(), s, s + n);
  }
  void str(std::string_view s) {
    u32(static_cast<uint32_t>(s.size()));
    bytes(s.data(), s.size());
  }
  // Starts a record whose length is patched by end().
  std::size_t begin(uint8_t op) {
    u8(op);
    const std::size_t at = b_.size();
    u64(0);
    return at;
  }
  void end(std::size_t at) { patch(at, b_.size() - at - 8, 8); }
  // A map or array: u32 byte length patched by end_block().
  std::size_t begin_block() {
    const std::size_t at = b_.size();
    u32(0);
    return at;
  }
  void end_block(std::size_t at) { patch(at, b_.size() - at - 4, 4); }

 private:
  void le(uint64_t v, int n) {
    for (int i = 0; i < n; ++i) b_.push_back(static_cast<std::byte>((v >> (8 * i)) & 0xFFU));
  }
  void patch(std::size_t at, uint64_t v, int n) {
    for (int i = 0; i < n; ++i) b_[at + static_cast<std::size_t>(i)] = static_cast<std::byte>((v >> (8 * i)) & 0xFFU);
  }
  std::vector<std::byte>& b_;
};

std::span<const std::byte> as_bytes(std::string_view s) {
  return {reinterpret_cast<const std::byte*>(s.data()), s.size()};
}

}  // namespace

uint32_t crc32(std::span<const std::byte> data, uint32_t crc) noexcept {
  crc = ~crc;
  for (const std::byte b : data) crc = kCrcTable[(crc ^ std::to_integer<uint32_t>(b)) & 0xFFU] ^ (crc >> 8);
  return ~crc;
}

// ---------------------------------------------------------------------------------------------
// Writer

McapWriter::McapWriter(const std::string& path, std::string profile, std::string library) : path_(path) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) throw std::runtime_error(path + ": cannot open for writing: " + std::strerror(errno));
  std::vector<std::byte> b;
  Out o(b);
  o.bytes(kMagic.data(), kMagic.size());
  const auto at = o.begin(kHeader);
  o.str(profile);
  o.str(library);
  o.end(at);
  put(b.data(), b.size());
  sync();  // a writer killed before its first chunk still leaves a recognisable file
}

McapWriter::~McapWriter() {
  try {
    close();
  } catch (...) {
    // Destructors must not throw; close() explicitly to see the error.
  }
  if (file_ != nullptr) std::fclose(file_);
}

void McapWriter::put(const void* p, std::size_t n) {
  if (n == 0) return;
  if (std::fwrite(p, 1, n, file_) != n) fail_io();
  offset_ += n;
}

void McapWriter::sync() {
  if (std::fflush(file_) != 0) fail_io();
}

void McapWriter::fail_io() {
  // The file may end in a partial record now: appending more would hide that from readers, so
  // the writer stops here (what is on disk reads as a truncated file).
  const int err = errno;
  std::fclose(file_);
  file_ = nullptr;
  broken_ = true;
  throw std::runtime_error(path_ + ": write failed: " + std::strerror(err));
}

void McapWriter::check_open(const char* what) const {
  if (broken_) throw std::runtime_error(path_ + ": " + what + ": the writer stopped after a write error");
  if (file_ == nullptr) throw std::logic_error(path_ + ": " + what + " after close()");
}

uint16_t McapWriter::add_schema(std::string_view name, std::string_view encoding, std::string_view data) {
  check_open("add_schema()");
  if (schema_records_.size() >= 0xFFFF) throw std::length_error(path_ + ": too many schemas");
  const auto id = static_cast<uint16_t>(schema_records_.size() + 1);
  auto& rec = schema_records_.emplace_back();
  Out o(rec);
  const auto at = o.begin(kSchema);
  o.u16(id);
  o.str(name);
  o.str(encoding);
  o.str(data);  // bytes with a u32 length: the same layout as a string
  o.end(at);
  // Into the open chunk, so it precedes (in the same chunk or an earlier one) every use.
  chunk_.insert(chunk_.end(), rec.begin(), rec.end());
  stats_.schema_count = id;
  return id;
}

uint16_t McapWriter::add_channel(uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                                 const std::map<std::string, std::string>& metadata) {
  check_open("add_channel()");
  if (schema_id > schema_records_.size()) {
    throw std::invalid_argument(path_ + ": channel '" + std::string(topic) + "': unknown schema id " +
                                std::to_string(schema_id));
  }
  if (channel_records_.size() >= 0xFFFF) throw std::length_error(path_ + ": too many channels");
  const auto id = static_cast<uint16_t>(channel_records_.size() + 1);
  auto& rec = channel_records_.emplace_back();
  Out o(rec);
  const auto at = o.begin(kChannel);
  o.u16(id);
  o.u16(schema_id);
  o.str(topic);
  o.str(message_encoding);
  const auto map = o.begin_block();
  for (const auto& [k, v] : metadata) {
    o.str(k);
    o.str(v);
  }
  o.end_block(map);
  o.end(at);
  chunk_.insert(chunk_.end(), rec.begin(), rec.end());
  chunk_index_.emplace_back();
  stats_.channel_count = id;
  return id;
}

void McapWriter::write(uint16_t channel, uint32_t sequence, uint64_t log_time_ns, uint64_t publish_time_ns,
                       std::span<const std::byte> data) {
  check_open("write()");
  if (channel == 0 || channel > channel_records_.size()) {
    throw std::invalid_argument(path_ + ": write() on unknown channel " + std::to_string(channel));
  }
  if (chunk_messages_ == 0) {
    chunk_start_ = log_time_ns;
    chunk_end_ = log_time_ns;
  }
  chunk_start_ = std::min(chunk_start_, log_time_ns);
  chunk_end_ = std::max(chunk_end_, log_time_ns);
  chunk_index_[channel - 1U].emplace_back(log_time_ns, chunk_.size());

  Out o(chunk_);
  o.u8(kMessage);
  o.u64(kMessagePrefix + data.size());
  o.u16(channel);
  o.u32(sequence);
  o.u64(log_time_ns);
  o.u64(publish_time_ns);
  o.bytes(data.data(), data.size());
  ++chunk_messages_;

  if (stats_.message_count == 0) {
    stats_.message_start_time = log_time_ns;
    stats_.message_end_time = log_time_ns;
  }
  stats_.message_start_time = std::min(stats_.message_start_time, log_time_ns);
  stats_.message_end_time = std::max(stats_.message_end_time, log_time_ns);
  ++stats_.message_count;
  ++stats_.channel_message_counts[channel];

  if (chunk_.size() >= chunk_size_) {
    close_chunk();
    sync();  // one syscall per chunk: a full chunk is as durable as a flushed one
  }
}

void McapWriter::write(uint16_t channel, uint32_t sequence, uint64_t log_time_ns, uint64_t publish_time_ns,
                       std::string_view data) {
  write(channel, sequence, log_time_ns, publish_time_ns, as_bytes(data));
}

void McapWriter::close_chunk() {
  if (chunk_.empty()) return;
  if (chunk_messages_ == 0) {
    // Only Schema/Channel records: valid as they are in the data section, no chunk needed
    // (a chunk index without messages would need zero times and no message indexes).
    put(chunk_.data(), chunk_.size());
    chunk_.clear();
    return;
  }
  ChunkIndexEntry e{};
  e.start_time = chunk_start_;
  e.end_time = chunk_end_;
  e.chunk_offset = offset_;
  e.records_size = chunk_.size();

  std::vector<std::byte> head;
  Out h(head);
  h.u8(kChunk);
  h.u64(kChunkPrefix + chunk_.size());
  h.u64(chunk_start_);
  h.u64(chunk_end_);
  h.u64(chunk_.size());  // uncompressed size
  h.u32(crc32(chunk_));  // CRC of the uncompressed records
  h.str("");             // compression: none
  h.u64(chunk_.size());
  put(head.data(), head.size());
  put(chunk_.data(), chunk_.size());
  e.chunk_length = offset_ - e.chunk_offset;

  // MessageIndex records right after the chunk, one per channel with messages in it; entries
  // by log time (readers may binary-search them), offsets relative to the chunk's records.
  std::vector<std::byte> idx;
  Out o(idx);
  for (std::size_t c = 0; c < chunk_index_.size(); ++c) {
    auto& entries = chunk_index_[c];
    if (entries.empty()) continue;
    if (!std::is_sorted(entries.begin(), entries.end())) std::sort(entries.begin(), entries.end());
    const auto channel = static_cast<uint16_t>(c + 1);
    e.index_offsets.emplace_back(channel, offset_ + idx.size());
    const auto at = o.begin(kMessageIndex);
    o.u16(channel);
    o.u32(static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) {
      o.u64(t);
      o.u64(off);
    }
    o.end(at);
    entries.clear();  // keeps its capacity for the next chunk
  }
  e.index_length = idx.size();
  put(idx.data(), idx.size());

  chunks_.push_back(std::move(e));
  ++stats_.chunk_count;
  chunk_.clear();
  chunk_messages_ = 0;
}

void McapWriter::flush() {
  if (broken_) check_open("flush()");
  if (file_ == nullptr) return;
  close_chunk();
  sync();
}

void McapWriter::close() {
  if (file_ == nullptr) return;
  close_chunk();

  std::vector<std::byte> b;
  Out o(b);
  auto at = o.begin(kDataEnd);
  o.u32(0);  // data section CRC: not computed (allowed by the spec)
  o.end(at);
  const uint64_t summary_start = offset_ + b.size();
  const std::size_t summary_begin = b.size();

  // Summary groups, each remembered as (opcode, start, length) for its SummaryOffset.
  std::vector<std::array<uint64_t, 3>> groups;
  auto group = [&](uint8_t op, std::size_t from) {
    if (b.size() > from) groups.push_back({op, offset_ + from, b.size() - from});
  };
  std::size_t from = b.size();
  for (const auto& r : schema_records_) o.bytes(r.data(), r.size());
  group(kSchema, from);
  from = b.size();
  for (const auto& r : channel_records_) o.bytes(r.data(), r.size());
  group(kChannel, from);

  from = b.size();
  at = o.begin(kStatistics);
  o.u64(stats_.message_count);
  o.u16(stats_.schema_count);
  o.u32(stats_.channel_count);
  o.u32(0);  // attachments
  o.u32(0);  // metadata
  o.u32(stats_.chunk_count);
  o.u64(stats_.message_start_time);
  o.u64(stats_.message_end_time);
  auto map = o.begin_block();
  for (const auto& [c, n] : stats_.channel_message_counts) {
    o.u16(c);
    o.u64(n);
  }
  o.end_block(map);
  o.end(at);
  group(kStatistics, from);

  from = b.size();
  for (const auto& e : chunks_) {
    at = o.begin(kChunkIndex);
    o.u64(e.start_time);
    o.u64(e.end_time);
    o.u64(e.chunk_offset);
    o.u64(e.chunk_length);
    map = o.begin_block();
    for (const auto& [c, off] : e.index_offsets) {
      o.u16(c);
      o.u64(off);
    }
    o.end_block(map);
    o.u64(e.index_length);
    o.str("");
    o.u64(e.records_size);  // compressed size = uncompressed size without compression
    o.u64(e.records_size);
    o.end(at);
  }
  group(kChunkIndex, from);

  const uint64_t summary_offset_start = offset_ + b.size();
  for (const auto& [op, start, len] : groups) {
    at = o.begin(kSummaryOffset);
    o.u8(static_cast<uint8_t>(op));
    o.u64(start);
    o.u64(len);
    o.end(at);
  }
  o.u8(kFooter);
  o.u64(8 + 8 + 4);
  o.u64(summary_start);
  o.u64(summary_offset_start);
  // Summary CRC: from the summary start through the footer's summary_offset_start field.
  o.u32(crc32(std::span<const std::byte>(b).subspan(summary_begin)));
  o.bytes(kMagic.data(), kMagic.size());

  put(b.data(), b.size());
  std::FILE* f = std::exchange(file_, nullptr);
  if (std::fclose(f) != 0) throw std::runtime_error(path_ + ": write failed: " + std::strerror(errno));
}

// ---------------------------------------------------------------------------------------------
// Reader

const McapChannel* McapInfo::channel(uint16_t id) const noexcept {
  for (const auto& c : channels) {
    if (c.id == id) return &c;
  }
  return nullptr;
}

const McapSchema* McapInfo::schema(uint16_t id) const noexcept {
  for (const auto& s : schemas) {
    if (s.id == id) return &s;
  }
  return nullptr;
}

namespace {

// A field would run past the end of its record or map.
struct Malformed {
  const char* what;
};

// Bounded little-endian parsing of a record's content.
class In {
 public:
  explicit In(std::span<const std::byte> d) : d_(d) {}
  [[nodiscard]] std::size_t left() const noexcept { return d_.size() - pos_; }
  [[nodiscard]] std::size_t pos() const noexcept { return pos_; }
  uint8_t u8() { return static_cast<uint8_t>(le(1, "u8")); }
  uint16_t u16() { return static_cast<uint16_t>(le(2, "u16")); }
  uint32_t u32() { return static_cast<uint32_t>(le(4, "u32")); }
  uint64_t u64() { return le(8, "u64"); }
  std::span<const std::byte> take(uint64_t n, const char* what) {
    if (n > left()) throw Malformed{what};
    const auto s = d_.subspan(pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return s;
  }
  std::string str(const char* what) {
    const auto s = take(u32(), what);
    return {reinterpret_cast<const char*>(s.data()), s.size()};
  }

 private:
  uint64_t le(std::size_t n, const char* what) {
    if (n > left()) throw Malformed{what};
    uint64_t v = 0;
    for (std::size_t i = 0; i < n; ++i) v |= std::to_integer<uint64_t>(d_[pos_ + i]) << (8 * i);
    pos_ += n;
    return v;
  }
  std::span<const std::byte> d_;
  std::size_t pos_ = 0;
};

class LinearReader {
 public:
  LinearReader(const std::string& path, const McapMessageCallback& cb) : path_(path), cb_(cb) {}
  ~LinearReader() {
    if (f_ != nullptr) std::fclose(f_);
  }
  LinearReader(const LinearReader&) = delete;
  LinearReader& operator=(const LinearReader&) = delete;

  McapInfo run() {
    f_ = std::fopen(path_.c_str(), "rb");
    if (f_ == nullptr) fail(std::string("cannot open: ") + std::strerror(errno));
    struct stat st {};
    if (fstat(fileno(f_), &st) != 0) fail(std::string("cannot stat: ") + std::strerror(errno));
    size_ = static_cast<uint64_t>(st.st_size);

    if (!magic("leading")) return std::move(info_);
    bool first = true;
    while (true) {
      const uint64_t start = pos_;
      const uint64_t left = size_ - pos_;
      if (left == 0) {
        truncate(start, "file ends after byte " + std::to_string(start) + " without a Footer");
        break;
      }
      if (left < kRecordHeader) {
        truncate(start, "file ends inside a record header at byte " + std::to_string(start));
        break;
      }
      std::array<std::byte, kRecordHeader> h{};
      read(h.data(), h.size());
      In hi(h);
      const uint8_t op = hi.u8();
      const uint64_t len = hi.u64();
      if (first && op != kHeader) {
        fail("not an MCAP file: first record (opcode " + std::to_string(op) + ") is not a Header");
      }
      first = false;
      if (len > size_ - pos_) {
        truncate(start, "file ends inside a " + std::string(op_name(op)) + " record at byte " + std::to_string(start) +
                            " (" + std::to_string(len) + " bytes of content, " + std::to_string(size_ - pos_) +
                            " present)");
        break;
      }
      if (op == kMessageIndex || op == kChunkIndex) {
        if (op == kChunkIndex) ++info_.chunk_index_count;
        skip(len);  // the linear reader does not need indexes
        continue;
      }
      buf_.resize(static_cast<std::size_t>(len));
      read(buf_.data(), buf_.size());
      try {
        if (record(op, start, buf_)) break;  // Footer
      } catch (const Malformed& m) {
        fail(std::string(op_name(op)) + " record at byte " + std::to_string(start) + ": " + m.what +
             " field runs past the end of the record");
      }
    }
    return std::move(info_);
  }

 private:
  [[noreturn]] void fail(const std::string& why) const { throw std::runtime_error(path_ + ": " + why); }

  void truncate(uint64_t at, std::string why) {
    info_.truncated = true;
    info_.truncated_at = at;
    info_.truncation_reason = std::move(why);
  }

  void read(void* p, std::size_t n) {
    if (std::fread(p, 1, n, f_) != n) fail("read failed at byte " + std::to_string(pos_));
    pos_ += n;
  }

  void skip(uint64_t n) {
    if (fseeko(f_, static_cast<off_t>(n), SEEK_CUR) != 0) fail("seek failed at byte " + std::to_string(pos_));
    pos_ += n;
  }

  // The leading or closing magic; false (truncated) when the file ends inside it.
  bool magic(const char* which) {
    const uint64_t start = pos_;
    const auto n = static_cast<std::size_t>(std::min<uint64_t>(kMagic.size(), size_ - pos_));
    std::array<uint8_t, 8> m{};
    read(m.data(), n);
    if (!std::equal(m.begin(), m.begin() + static_cast<std::ptrdiff_t>(n), kMagic.begin())) {
      fail(std::string("not an MCAP file: bad ") + which + " magic at byte " + std::to_string(start));
    }
    if (n < kMagic.size()) {
      truncate(start, size_ == 0 ? std::string("empty file")
                                 : std::string("file ends inside the ") + which + " magic");
      return false;
    }
    return true;
  }

  void schema(In& in) {
    McapSchema s;
    s.id = in.u16();
    s.name = in.str("name");
    s.encoding = in.str("encoding");
    s.data = in.str("data");
    if (info_.schema(s.id) == nullptr) info_.schemas.push_back(std::move(s));  // the summary repeats it
  }

  void channel(In& in) {
    McapChannel c;
    c.id = in.u16();
    c.schema_id = in.u16();
    c.topic = in.str("topic");
    c.message_encoding = in.str("message_encoding");
    In map(in.take(in.u32(), "metadata"));
    while (map.left() > 0) {
      std::string k = map.str("metadata key");
      c.metadata[std::move(k)] = map.str("metadata value");
    }
    if (info_.channel(c.id) == nullptr) info_.channels.push_back(std::move(c));
  }

  // A Message record's content; `where` names it in errors.
  void message(In& in, const std::string& where) {
    McapMessageView m;
    m.channel_id = in.u16();
    m.sequence = in.u32();
    m.log_time_ns = in.u64();
    m.publish_time_ns = in.u64();
    m.data = in.take(in.left(), "data");
    const McapChannel* c = info_.channel(m.channel_id);
    if (c == nullptr) fail(where + ": message on channel " + std::to_string(m.channel_id) + " declared nowhere before");
    ++info_.message_count;
    if (cb_) cb_(*c, m);
  }

  void chunk(In& in, uint64_t start) {
    const std::string where = "chunk at byte " + std::to_string(start);
    in.u64();  // message start time
    in.u64();  // message end time
    const uint64_t uncompressed_size = in.u64();
    const uint32_t crc = in.u32();
    const std::string compression = in.str("compression");
    const auto records = in.take(in.u64(), "records");
    if (!compression.empty()) fail(where + ": unsupported compression '" + compression + "'");
    if (uncompressed_size != records.size()) {
      fail(where + ": uncompressed size " + std::to_string(uncompressed_size) + " but " +
           std::to_string(records.size()) + " bytes of records");
    }
    if (crc != 0) {
      const uint32_t actual = crc32(records);
      if (actual != crc) {
        fail(where + ": CRC mismatch (stored " + std::to_string(crc) + ", computed " + std::to_string(actual) + ")");
      }
    }
    In r(records);
    while (r.left() > 0) {
      const std::size_t at = r.pos();
      try {
        const uint8_t op = r.u8();
        In rec(r.take(r.u64(), "record"));
        switch (op) {
          case kSchema: schema(rec); break;
          case kChannel: channel(rec); break;
          case kMessage: message(rec, where); break;
          default: break;  // not allowed in chunks by the spec; harmless to skip
        }
      } catch (const Malformed& m) {
        fail(where + ": record at offset " + std::to_string(at) + " in the chunk: " + m.what +
             " field runs past the end");
      }
    }
    ++info_.chunk_count;
  }

  void statistics(In& in) {
    McapStatistics s;
    s.message_count = in.u64();
    s.schema_count = in.u16();
    s.channel_count = in.u32();
    in.u32();  // attachments
    in.u32();  // metadata
    s.chunk_count = in.u32();
    s.message_start_time = in.u64();
    s.message_end_time = in.u64();
    In map(in.take(in.u32(), "channel_message_counts"));
    while (map.left() > 0) {
      const uint16_t c = map.u16();
      s.channel_message_counts[c] = map.u64();
    }
    info_.statistics = std::move(s);
  }

  // One complete top-level record; true after the Footer (and the closing magic).
  bool record(uint8_t op, uint64_t start, std::span<const std::byte> content) {
    In in(content);
    switch (op) {
      case kHeader:
        info_.profile = in.str("profile");
        info_.library = in.str("library");
        break;
      case kSchema: schema(in); break;
      case kChannel: channel(in); break;
      case kMessage: message(in, "Message record at byte " + std::to_string(start)); break;
      case kChunk: chunk(in, start); break;
      case kStatistics: statistics(in); break;
      case kFooter:
        magic("closing");  // a cut closing magic: everything was read, still truncated
        return true;
      default: break;  // DataEnd, SummaryOffset, attachments, metadata, unknown opcodes
    }
    return false;
  }

  const std::string& path_;
  const McapMessageCallback& cb_;
  std::FILE* f_ = nullptr;
  uint64_t size_ = 0;
  uint64_t pos_ = 0;
  std::vector<std::byte> buf_;
  McapInfo info_;
};

}  // namespace

McapInfo for_each_message(const std::string& path, const McapMessageCallback& on_message) {
  return LinearReader(path, on_message).run();
}

McapContent read_mcap(const std::string& path) {
  McapContent out;
  std::vector<McapMessage> messages;
  McapInfo info = for_each_message(path, [&](const McapChannel&, const McapMessageView& m) {
    messages.push_back({m.channel_id, m.sequence, m.log_time_ns, m.publish_time_ns, {m.data.begin(), m.data.end()}});
  });
  static_cast<McapInfo&>(out) = std::move(info);
  out.messages = std::move(messages);
  return out;
}

}  // namespace hil::record
