#pragma once
/// @file sdo.hpp
/// Service data objects (CiA 301 §7.2.4): expedited and segmented upload and download, server
/// (on the device) and client (gateway / command-line side). Block transfer is not supported:
/// its command specifiers are answered with abort 0x05040001.
///
/// Frames (always dlc 8; client -> server on 0x600 + id, server -> client on 0x580 + id):
///
/// | request / response                 | byte 0                        | bytes 1-3    | 4-7    |
/// |------------------------------------|-------------------------------|--------------|--------|
/// | initiate download, expedited       | 0x23/0x27/0x2B/0x2F (4..1 B)  | idx LE, sub  | data   |
/// |   ... size not indicated           | 0x22                          | idx LE, sub  | data   |
/// | initiate download, segmented       | 0x21 (0x20: no size)          | idx LE, sub  | size LE|
/// | initiate download response         | 0x60                          | idx LE, sub  | 0      |
/// | download segment                   | 000t nnnc: t toggle, n unused, c last | data bytes 1-7 |
/// | download segment response          | 0x20 / 0x30 (toggle)          | 0            | 0      |
/// | initiate upload                    | 0x40                          | idx LE, sub  | 0      |
/// | initiate upload response, expedited| 0x43/0x47/0x4B/0x4F (4..1 B)  | idx LE, sub  | data   |
/// | initiate upload response, segmented| 0x41                          | idx LE, sub  | size LE|
/// | upload segment request             | 0x60 / 0x70 (toggle)          | 0            | 0      |
/// | upload segment response            | 000t nnnc                     | data bytes 1-7        |
/// | abort                              | 0x80                          | idx LE, sub  | code LE|
///
/// Server checks and their abort codes: unknown or out-of-sequence command specifier
/// (invalid_command), toggle bit (toggle_bit), object / sub-index (no_object / no_sub), access
/// (read_only / write_only), fixed-size type vs indicated size (length_mismatch), more data
/// than indicated or than the object holds (length_too_high), less than indicated
/// (length_too_low), limits (value_range), the object's write hook (its code), local control
/// set and index >= 0x2000 (local_control), no request within the timeout during a segmented
/// transfer (timeout). A request that is not 8 bytes long is dropped without an answer
/// (RxResult::rejected). An abort from the client ends the transfer silently.
///
/// Client: one transfer at a time. It aborts a transfer (and reports the code) on a response
/// with another index/sub-index (general), an unexpected command specifier (invalid_command),
/// a toggle error (toggle_bit), more data than its buffer or than indicated (length_too_high),
/// less than indicated (length_too_low), or no response within the timeout (timeout). A server
/// abort ends the transfer with the server's code. Frames that are not 8 bytes are dropped.
///
/// Real-time note: after construction no function allocates, throws or blocks. Transfer buffers
/// are sized at construction (server: the dictionary's largest value).

#include <linux/can.h>

#include <cstdint>
#include <span>
#include <vector>

#include "bus/canopen/object_dictionary.hpp"
#include "bus/canopen/queue.hpp"
#include "bus/canopen/types.hpp"

namespace hil::canopen {

/// Command specifier (bits 7-5 of byte 0).
namespace sdo {
inline constexpr uint8_t kCcsDownloadSegment = 0;
inline constexpr uint8_t kCcsInitiateDownload = 1;
inline constexpr uint8_t kCcsInitiateUpload = 2;
inline constexpr uint8_t kCcsUploadSegment = 3;
inline constexpr uint8_t kCsAbort = 4;
inline constexpr uint8_t kScsUploadSegment = 0;
inline constexpr uint8_t kScsDownloadSegment = 1;
inline constexpr uint8_t kScsInitiateUpload = 2;
inline constexpr uint8_t kScsInitiateDownload = 3;
/// Default time a peer may take before a transfer is aborted [ns].
inline constexpr int64_t kDefaultTimeoutNs = 1'000'000'000;

/// Multiplexer (index, sub-index) and data word of an SDO frame, shared by server and client.
[[nodiscard]] inline uint16_t frame_index(const can_frame& f) noexcept {
  return static_cast<uint16_t>(f.data[1] | (f.data[2] << 8));
}
[[nodiscard]] inline uint32_t frame_u32(const can_frame& f) noexcept {
  return detail::load_le(std::span<const uint8_t>(f.data + 4, 4));
}
inline void put_mux(can_frame& f, uint16_t index, uint8_t sub) noexcept {
  f.data[1] = static_cast<uint8_t>(index);
  f.data[2] = static_cast<uint8_t>(index >> 8);
  f.data[3] = sub;
}
}  // namespace sdo

/// The abort frame on `cob_id`.
[[nodiscard]] can_frame encode_sdo_abort(uint32_t cob_id, uint16_t index, uint8_t sub,
                                         AbortCode code) noexcept;

struct SdoServerCounters {
  uint64_t requests = 0;  ///< well-formed requests processed
  uint64_t rejected = 0;  ///< requests dropped (not 8 bytes)
  uint64_t aborts_sent = 0;
  uint64_t aborts_received = 0;
  uint64_t timeouts = 0;
  uint64_t downloads = 0;  ///< completed downloads
  uint64_t uploads = 0;    ///< completed uploads
};

class SdoServer {
 public:
  /// Serves `od` as node `node_id` on the default COB-IDs (0x600 + id in, 0x580 + id out).
  /// timeout_ns [ns]: longest pause between client requests within a segmented transfer.
  SdoServer(ObjectDictionary& od, uint8_t node_id, int64_t timeout_ns = sdo::kDefaultTimeoutNs);
  SdoServer(const SdoServer&) = delete;
  SdoServer& operator=(const SdoServer&) = delete;

  /// Handles a frame on the request COB-ID; ignored for any other frame.
  [[nodiscard]] RxResult on_frame(const can_frame& f, int64_t now_ns, FrameQueue& out) noexcept;
  /// Aborts a segmented transfer with timeout when the client has been silent too long.
  void on_tick(int64_t now_ns, FrameQueue& out) noexcept;
  /// Drops any transfer in progress without a frame (NMT reset, stop).
  void reset() noexcept { state_ = State::idle; }

  /// COB-IDs (11 bits) of requests (client -> server) and responses.
  void set_cob_ids(uint32_t rx_cob_id, uint32_t tx_cob_id) noexcept;
  [[nodiscard]] uint32_t rx_cob_id() const noexcept { return rx_id_; }
  [[nodiscard]] uint32_t tx_cob_id() const noexcept { return tx_id_; }
  /// While set, downloads to index >= 0x2000 are refused with local_control.
  void set_local_control(bool on) noexcept { local_control_ = on; }

  [[nodiscard]] bool busy() const noexcept { return state_ != State::idle; }
  [[nodiscard]] const SdoServerCounters& counters() const noexcept { return counters_; }
  /// Code of the last abort sent or received (none before the first).
  [[nodiscard]] AbortCode last_abort() const noexcept { return last_abort_; }

 private:
  enum class State : uint8_t { idle, downloading, uploading };
  void abort(uint16_t index, uint8_t sub, AbortCode code, FrameQueue& out) noexcept;
  void respond(const can_frame& f, FrameQueue& out) noexcept;
  void initiate_download(const can_frame& f, int64_t now_ns, FrameQueue& out) noexcept;
  void download_segment(const can_frame& f, int64_t now_ns, FrameQueue& out) noexcept;
  void initiate_upload(const can_frame& f, int64_t now_ns, FrameQueue& out) noexcept;
  void upload_segment(const can_frame& f, int64_t now_ns, FrameQueue& out) noexcept;

  ObjectDictionary& od_;
  int64_t timeout_ns_;
  uint32_t rx_id_;
  uint32_t tx_id_;
  bool local_control_ = false;
  State state_ = State::idle;
  uint16_t index_ = 0;
  uint8_t sub_ = 0;
  bool size_indicated_ = false;
  std::size_t size_ = 0;    // indicated (download) or total (upload) size
  std::size_t offset_ = 0;  // bytes received / sent so far
  uint8_t toggle_ = 0;      // expected toggle of the next segment request
  int64_t last_ns_ = 0;
  std::vector<uint8_t> buffer_;
  SdoServerCounters counters_;
  AbortCode last_abort_ = AbortCode::none;
};

/// How a client transfer ended.
enum class SdoOutcome : uint8_t {
  none,  ///< nothing finished yet
  success,
  server_abort,  ///< the server aborted; code = its abort code
  client_abort,  ///< this client aborted (protocol error, abort()); code = the code it sent
  timeout,       ///< no response in time; an abort with code timeout was sent
};

struct SdoResult {
  SdoOutcome outcome = SdoOutcome::none;
  AbortCode code = AbortCode::none;
  uint16_t index = 0;
  uint8_t sub = 0;
  bool upload = false;
  std::size_t size = 0;   ///< bytes transferred
  uint32_t sequence = 0;  ///< increments with every finished transfer
};

class SdoClient {
 public:
  /// Client of node `server_node_id` (requests on 0x600 + id, responses on 0x580 + id), with
  /// room for `buffer_bytes` of upload data and `timeout_ns` [ns] per response.
  SdoClient(uint8_t server_node_id, std::size_t buffer_bytes,
            int64_t timeout_ns = sdo::kDefaultTimeoutNs);

  /// Starts writing `data` to index/sub. Expedited up to 4 bytes (unless force_segmented),
  /// segmented with size indicated otherwise. False (nothing sent) when busy, or data is empty
  /// or larger than the buffer.
  [[nodiscard]] bool start_download(uint16_t index, uint8_t sub, std::span<const uint8_t> data,
                                    int64_t now_ns, FrameQueue& out,
                                    bool force_segmented = false) noexcept;
  /// Starts reading index/sub. False when busy.
  [[nodiscard]] bool start_upload(uint16_t index, uint8_t sub, int64_t now_ns,
                                  FrameQueue& out) noexcept;

  /// Handles a response frame; ignored unless on the response COB-ID.
  [[nodiscard]] RxResult on_frame(const can_frame& f, int64_t now_ns, FrameQueue& out) noexcept;
  /// Aborts with timeout when the server has not answered within the timeout.
  void on_tick(int64_t now_ns, FrameQueue& out) noexcept;
  /// Aborts the transfer in progress with `code` (sent to the server). No-op when idle.
  void abort(AbortCode code, FrameQueue& out) noexcept;

  [[nodiscard]] bool busy() const noexcept { return state_ != State::idle; }
  /// The last finished transfer.
  [[nodiscard]] const SdoResult& result() const noexcept { return result_; }
  /// Bytes of the last successful upload.
  [[nodiscard]] std::span<const uint8_t> data() const noexcept {
    return {buffer_.data(), result_.upload ? result_.size : 0};
  }
  [[nodiscard]] uint8_t server_node_id() const noexcept { return node_id_; }
  [[nodiscard]] uint64_t rejected() const noexcept { return rejected_; }

 private:
  enum class State : uint8_t {
    idle,
    download_initiate,
    download_segment,
    upload_initiate,
    upload_segment
  };
  void finish(SdoOutcome outcome, AbortCode code) noexcept;
  void local_abort(AbortCode code, FrameQueue& out) noexcept;
  void send_download_segment(FrameQueue& out) noexcept;
  void send(const can_frame& f, int64_t now_ns, FrameQueue& out) noexcept;

  uint8_t node_id_;
  uint32_t tx_id_;  // requests
  uint32_t rx_id_;  // responses
  int64_t timeout_ns_;
  State state_ = State::idle;
  uint16_t index_ = 0;
  uint8_t sub_ = 0;
  std::size_t size_ = 0;
  bool size_indicated_ = false;
  std::size_t offset_ = 0;
  uint8_t toggle_ = 0;
  bool last_segment_sent_ = false;
  int64_t last_ns_ = 0;
  std::vector<uint8_t> buffer_;
  SdoResult result_;
  uint64_t rejected_ = 0;
};

}  // namespace hil::canopen
