#pragma once
/// @file eds.hpp
/// Electronic data sheets (CiA 306 v1.3 INI format): parse an .eds file, build an object
/// dictionary from it, and check a dictionary against it.
///
/// Understood: [FileInfo], [DeviceInfo] (vendor/product/revision numbers, BaudRate_*,
/// NrOfRXPDO/NrOfTXPDO, Granularity, ...), [Comments], [MandatoryObjects] / [OptionalObjects] /
/// [ManufacturerObjects] (SupportedObjects=N, 1..N=index), object sections [XXXX] and
/// sub-object sections [XXXXsubN] (N hexadecimal) with ParameterName, ObjectType (0x7 VAR
/// default, 0x8 ARRAY, 0x9 RECORD, 0x2 DOMAIN), SubNumber, DataType, AccessType
/// (ro/wo/rw/rwr/rww/const), DefaultValue, PDOMapping, LowLimit, HighLimit. Numbers are decimal,
/// 0x-hexadecimal or 0-octal, optionally negative; DefaultValue/limits may be
/// "$NODEID+0x180" (sums of terms, $NODEID anywhere). Keys and section names are
/// case-insensitive; ';' starts a comment line. Other keys are ignored, except that
/// CompactSubObj != 0 is refused (not supported).
///
/// Checks at parse time, each an EdsError "FILE:LINE: [SECTION] message":
///   a line that is neither [section], key=value, comment nor blank; a section or key given
///   twice; a missing required section ([FileInfo], [DeviceInfo], [MandatoryObjects]) or key
///   (ParameterName, DataType, AccessType, SubNumber); a bad number; an unknown DataType,
///   AccessType or ObjectType; an object listed but without its section ("missing section",
///   line of the list entry); an object section not listed; SubNumber not matching the
///   sub-sections; 0x1000/0x1001/0x1018 not in [MandatoryObjects]; NrOfRXPDO / NrOfTXPDO not
///   matching the 0x1400.. / 0x1800.. objects.
/// Values are checked when the dictionary is built (default not representable, outside the
/// limits), again as EdsError naming the sub-object's section and line.
///
/// Configure-time only: everything here allocates and may throw.

#include <cstdint>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "bus/canopen/object_dictionary.hpp"
#include "bus/canopen/types.hpp"

namespace hil::canopen {

/// A defect in an EDS file, with where it is.
class EdsError : public std::runtime_error {
 public:
  EdsError(std::string file, int line, std::string section, const std::string& message);
  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  /// 1-based line, 0 when the defect concerns the whole file (a missing section).
  [[nodiscard]] int line() const noexcept { return line_; }
  [[nodiscard]] const std::string& section() const noexcept { return section_; }

 private:
  std::string file_;
  int line_;
  std::string section_;
};

struct EdsSubObject {
  uint8_t sub = 0;
  std::string name;
  DataType type = DataType::unsigned8;
  Access access = Access::ro;
  bool pdo_mapping = false;
  std::string default_value;  ///< as written (may contain $NODEID)
  std::string low_limit;      ///< as written, empty when absent
  std::string high_limit;
  std::string section;   ///< e.g. "1018sub1"
  int line = 0;          ///< line of the section header
  int default_line = 0;  ///< line of DefaultValue= (section line when absent)
  int low_line = 0;      ///< line of LowLimit=
  int high_line = 0;     ///< line of HighLimit=
};

struct EdsObject {
  uint16_t index = 0;
  std::string name;
  ObjectType type = ObjectType::var;
  std::vector<EdsSubObject> subs;  ///< ascending sub-index; a VAR has one, sub-index 0
  std::string section;
  int line = 0;
};

struct EdsDeviceInfo {
  std::string vendor_name;
  uint32_t vendor_number = 0;
  std::string product_name;
  uint32_t product_number = 0;
  uint32_t revision_number = 0;
  std::string order_code;
  std::vector<unsigned> baud_rates_kbit;  ///< BaudRate_N=1 entries, ascending
  bool simple_boot_up_master = false;
  bool simple_boot_up_slave = false;
  unsigned granularity = 0;
  unsigned nr_rx_pdo = 0;
  unsigned nr_tx_pdo = 0;
  bool lss_supported = false;
};

struct Eds {
  std::string file;
  std::map<std::string, std::string> file_info;  ///< [FileInfo] keys as written
  EdsDeviceInfo device_info;
  std::vector<std::string> comments;  ///< [Comments] Line1..LineN
  std::vector<uint16_t> mandatory_objects;
  std::vector<uint16_t> optional_objects;
  std::vector<uint16_t> manufacturer_objects;
  std::vector<EdsObject> objects;  ///< ascending index

  [[nodiscard]] const EdsObject* find(uint16_t index) const noexcept;
};

/// Parses `text` as the content of `file_name` (used in error messages). Throws EdsError.
[[nodiscard]] Eds parse_eds_text(std::string_view text, const std::string& file_name);
/// Reads and parses a file. Throws EdsError (line 0) when it cannot be read.
[[nodiscard]] Eds parse_eds(const std::filesystem::path& path);

/// The object dictionary described by `eds` for node `node_id` ($NODEID resolved), not frozen.
/// Throws EdsError for a value that does not fit its type or limits.
[[nodiscard]] ObjectDictionary build_object_dictionary(const Eds& eds, uint8_t node_id);
/// parse_eds + build_object_dictionary.
[[nodiscard]] ObjectDictionary load_object_dictionary(const std::filesystem::path& path,
                                                      uint8_t node_id);

/// Differences between `od` and what `eds` describes for `node_id`: objects or sub-objects
/// missing on either side, object type, data type, access type, PDO mapping flag, default
/// value and limits. Each entry names the object ("0x2001sub0: AccessType: EDS rww, dictionary
/// ro"). Empty when they agree. Current values are not compared (only defaults).
[[nodiscard]] std::vector<std::string> check_against_eds(const ObjectDictionary& od, const Eds& eds,
                                                         uint8_t node_id);

/// Parses an EDS integer ("0x1A", "-5", "017", "$NODEID+0x180"). False on a malformed text.
[[nodiscard]] bool parse_eds_integer(std::string_view text, uint8_t node_id, int64_t& out);

}  // namespace hil::canopen
