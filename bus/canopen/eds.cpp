#include "bus/canopen/eds.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>

namespace hil::canopen {

namespace {

std::string lower(std::string_view s) {
  std::string r(s);
  for (auto& c : r) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

std::string hex4(uint16_t v) {
  char b[8];
  std::snprintf(b, sizeof b, "%04X", static_cast<unsigned>(v));
  return b;
}

std::string where_text(const std::string& file, int line, const std::string& section) {
  std::string w = file + ":";
  if (line > 0) w += std::to_string(line) + ":";
  if (!section.empty()) w += " [" + section + "]";
  return w;
}

struct Entry {
  std::string key;  // as written
  std::string value;
  int line = 0;
};

struct Section {
  std::string name;  // as written
  int line = 0;
  std::map<std::string, Entry> entries;  // by lower-case key
  [[nodiscard]] const Entry* get(const std::string& lower_key) const {
    const auto it = entries.find(lower_key);
    return it == entries.end() ? nullptr : &it->second;
  }
};

bool parse_unsigned_term(std::string_view t, int64_t& out) {
  if (t.empty()) return false;
  int base = 10;
  if (t.size() > 2 && t[0] == '0' && (t[1] == 'x' || t[1] == 'X')) {
    base = 16;
    t.remove_prefix(2);
  } else if (t.size() > 1 && t[0] == '0') {
    base = 8;
    t.remove_prefix(1);
  }
  if (t.empty() || t.size() > 16) return false;
  int64_t v = 0;
  for (const char c : t) {
    int d = 0;
    if (c >= '0' && c <= '9') {
      d = c - '0';
    } else if (base == 16 && c >= 'a' && c <= 'f') {
      d = c - 'a' + 10;
    } else if (base == 16 && c >= 'A' && c <= 'F') {
      d = c - 'A' + 10;
    } else {
      return false;
    }
    if (d >= base) return false;
    v = v * base + d;
    if (v > (int64_t{1} << 40)) return false;
  }
  out = v;
  return true;
}

// Parses a number of the kind CiA 306 allows for DataType/ObjectType/flags (no $NODEID).
bool parse_plain(std::string_view text, int64_t& out) {
  text = trim(text);
  bool neg = false;
  if (!text.empty() && text[0] == '-') {
    neg = true;
    text.remove_prefix(1);
  }
  if (text.find('$') != std::string_view::npos) return false;
  if (!parse_unsigned_term(trim(text), out)) return false;
  if (neg) out = -out;
  return true;
}

bool parse_real(std::string_view text, double& out) {
  const std::string s(trim(text));
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  out = std::strtod(s.c_str(), &end);
  return errno == 0 && end == s.c_str() + s.size() && std::isfinite(out);
}

bool parse_octets(std::string_view text, std::vector<uint8_t>& out) {
  std::string hex;
  for (const char c : text) {
    if (!std::isspace(static_cast<unsigned char>(c))) hex.push_back(c);
  }
  if (hex.size() % 2 != 0) return false;
  out.clear();
  for (std::size_t i = 0; i < hex.size(); i += 2) {
    int64_t v = 0;
    if (!parse_unsigned_term("0x" + hex.substr(i, 2), v)) return false;
    out.push_back(static_cast<uint8_t>(v));
  }
  return true;
}

// Section names: "1018" -> (0x1018, -1); "1018sub1" -> (0x1018, 1); otherwise false.
bool object_section(const std::string& lname, uint16_t& index, int& sub) {
  auto is_hex = [](char c) { return std::isxdigit(static_cast<unsigned char>(c)) != 0; };
  if (lname.size() < 4 || !std::all_of(lname.begin(), lname.begin() + 4, is_hex)) return false;
  index = static_cast<uint16_t>(std::stoul(lname.substr(0, 4), nullptr, 16));
  if (lname.size() == 4) {
    sub = -1;
    return true;
  }
  if (lname.compare(4, 3, "sub") != 0 || lname.size() < 8 || lname.size() > 9) return false;
  const std::string s = lname.substr(7);
  if (!std::all_of(s.begin(), s.end(), is_hex)) return false;
  sub = static_cast<int>(std::stoul(s, nullptr, 16));
  return true;
}

class Parser {
 public:
  Parser(std::string_view text, std::string file) : file_(std::move(file)) { split(text); }

  Eds run();

 private:
  [[noreturn]] void fail(int line, const std::string& section, const std::string& msg) const {
    throw EdsError(file_, line, section, msg);
  }
  void split(std::string_view text);
  const Section* section(const std::string& lname) const {
    const auto it = by_name_.find(lname);
    return it == by_name_.end() ? nullptr : &sections_[it->second];
  }
  const Section& required(const std::string& lname, const char* display) const {
    const Section* s = section(lname);
    if (s == nullptr) fail(0, display, "missing section");
    return *s;
  }
  const Entry& required_key(const Section& s, const std::string& lkey, const char* display) const {
    const Entry* e = s.get(lkey);
    if (e == nullptr) fail(s.line, s.name, std::string("missing key ") + display);
    return *e;
  }
  int64_t number(const Section& s, const Entry& e) const {
    int64_t v = 0;
    if (!parse_plain(e.value, v)) {
      fail(e.line, s.name, "bad number '" + e.value + "' for " + e.key);
    }
    return v;
  }
  void read_list(const std::string& lname, const char* display, std::vector<uint16_t>& out,
                 bool required_section);
  EdsSubObject read_sub(const Section& s, uint8_t sub) const;
  void check_value_syntax(const Section& s, const EdsSubObject& so) const;

  std::string file_;
  std::vector<Section> sections_;
  std::map<std::string, std::size_t> by_name_;  // lower-case name -> position
  std::map<uint16_t, int> listed_;              // index -> line of its list entry
};

void Parser::split(std::string_view text) {
  int line_no = 0;
  std::size_t pos = 0;
  Section* current = nullptr;
  if (text.size() >= 3 && static_cast<unsigned char>(text[0]) == 0xEF &&
      static_cast<unsigned char>(text[1]) == 0xBB && static_cast<unsigned char>(text[2]) == 0xBF) {
    pos = 3;  // UTF-8 byte order mark
  }
  while (pos <= text.size()) {
    const std::size_t nl = text.find('\n', pos);
    std::string_view raw =
        text.substr(pos, nl == std::string_view::npos ? text.size() - pos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
    ++line_no;
    const std::string_view line = trim(raw);
    if (line.empty() || line[0] == ';' || line[0] == '#') continue;
    if (line[0] == '[') {
      if (line.back() != ']') fail(line_no, "", "section header without ']'");
      const std::string name(trim(line.substr(1, line.size() - 2)));
      if (name.empty()) fail(line_no, "", "empty section name");
      const std::string lname = lower(name);
      const auto it = by_name_.find(lname);
      if (it != by_name_.end()) {
        fail(line_no, name,
             "section given twice (first at line " + std::to_string(sections_[it->second].line) +
                 ")");
      }
      by_name_[lname] = sections_.size();
      sections_.push_back(Section{name, line_no, {}});
      current = &sections_.back();
      continue;
    }
    const std::size_t eq = line.find('=');
    if (eq == std::string_view::npos)
      fail(line_no, current ? current->name : "", "expected key=value");
    if (current == nullptr) fail(line_no, "", "key=value before the first section");
    const std::string key(trim(line.substr(0, eq)));
    if (key.empty()) fail(line_no, current->name, "empty key");
    const std::string lkey = lower(key);
    if (current->entries.count(lkey) != 0) {
      fail(line_no, current->name,
           "key " + key + " given twice (first at line " +
               std::to_string(current->entries[lkey].line) + ")");
    }
    current->entries[lkey] = Entry{key, std::string(trim(line.substr(eq + 1))), line_no};
  }
}

void Parser::read_list(const std::string& lname, const char* display, std::vector<uint16_t>& out,
                       bool required_section) {
  const Section* s = section(lname);
  if (s == nullptr) {
    if (required_section) fail(0, display, "missing section");
    return;
  }
  const int64_t n = number(*s, required_key(*s, "supportedobjects", "SupportedObjects"));
  if (n < 0 || n > 0xFFFF) fail(s->line, s->name, "SupportedObjects out of range");
  for (int64_t i = 1; i <= n; ++i) {
    const Entry* e = s->get(std::to_string(i));
    if (e == nullptr) fail(s->line, s->name, "missing entry " + std::to_string(i));
    const int64_t index = number(*s, *e);
    if (index <= 0 || index > 0xFFFF) fail(e->line, s->name, "object index out of range");
    const auto idx = static_cast<uint16_t>(index);
    if (listed_.count(idx) != 0) {
      fail(e->line, s->name, "object 0x" + hex4(idx) + " listed twice");
    }
    if (lname == "manufacturerobjects" && (idx < 0x2000 || idx > 0x5FFF)) {
      fail(e->line, s->name,
           "object 0x" + hex4(idx) +
               " is not in the manufacturer range "
               "0x2000..0x5FFF");
    }
    if (section(lower(hex4(idx))) == nullptr) {
      fail(e->line, s->name,
           "missing section [" + hex4(idx) + "] for listed object 0x" + hex4(idx));
    }
    listed_[idx] = e->line;
    out.push_back(idx);
  }
}

void Parser::check_value_syntax(const Section& s, const EdsSubObject& so) const {
  const auto check = [&](const std::string& text, const char* key) {
    if (text.empty()) return;
    const Entry* e = s.get(lower(key));
    const int line = e != nullptr ? e->line : s.line;
    if (so.type == DataType::real32) {
      double d = 0;
      if (!parse_real(text, d)) fail(line, s.name, "bad number '" + text + "' for " + key);
    } else if (is_numeric(so.type)) {
      int64_t v = 0;
      if (!parse_eds_integer(text, 1, v))
        fail(line, s.name, "bad number '" + text + "' for " + key);
    } else if (std::string(key) != "DefaultValue") {
      fail(line, s.name, std::string(key) + " on a non-numeric type");
    } else if (so.type == DataType::octet_string) {
      std::vector<uint8_t> b;
      if (!parse_octets(text, b)) fail(line, s.name, "bad OCTET_STRING '" + text + "'");
    }
  };
  check(so.default_value, "DefaultValue");
  check(so.low_limit, "LowLimit");
  check(so.high_limit, "HighLimit");
}

EdsSubObject Parser::read_sub(const Section& s, uint8_t sub) const {
  EdsSubObject so;
  so.sub = sub;
  so.section = s.name;
  so.line = s.line;
  so.name = required_key(s, "parametername", "ParameterName").value;
  const Entry& dt = required_key(s, "datatype", "DataType");
  const int64_t t = number(s, dt);
  if (t < 0 || t > 0xFFFF || !data_type_from_index(static_cast<uint16_t>(t), so.type)) {
    fail(dt.line, s.name, "unknown DataType " + dt.value);
  }
  const Entry& at = required_key(s, "accesstype", "AccessType");
  const std::string a = lower(at.value);
  if (a == "ro") {
    so.access = Access::ro;
  } else if (a == "wo") {
    so.access = Access::wo;
  } else if (a == "rw") {
    so.access = Access::rw;
  } else if (a == "rwr") {
    so.access = Access::rwr;
  } else if (a == "rww") {
    so.access = Access::rww;
  } else if (a == "const") {
    so.access = Access::constant;
  } else {
    fail(at.line, s.name, "unknown AccessType '" + at.value + "'");
  }
  if (const Entry* e = s.get("pdomapping")) {
    const int64_t m = number(s, *e);
    if (m != 0 && m != 1) fail(e->line, s.name, "PDOMapping must be 0 or 1");
    so.pdo_mapping = m == 1;
  }
  so.default_line = so.low_line = so.high_line = s.line;
  if (const Entry* e = s.get("defaultvalue")) {
    so.default_value = e->value;
    so.default_line = e->line;
  }
  if (const Entry* e = s.get("lowlimit")) {
    so.low_limit = e->value;
    so.low_line = e->line;
  }
  if (const Entry* e = s.get("highlimit")) {
    so.high_limit = e->value;
    so.high_line = e->line;
  }
  check_value_syntax(s, so);
  return so;
}

Eds Parser::run() {
  Eds eds;
  eds.file = file_;
  const Section& fi = required("fileinfo", "FileInfo");
  for (const auto& [k, e] : fi.entries) eds.file_info[e.key] = e.value;

  const Section& di = required("deviceinfo", "DeviceInfo");
  auto text = [&](const char* k) {
    const Entry* e = di.get(lower(k));
    return e != nullptr ? e->value : std::string();
  };
  auto u32 = [&](const char* k) -> uint32_t {
    const Entry* e = di.get(lower(k));
    if (e == nullptr) return 0;
    const int64_t v = number(di, *e);
    if (v < 0 || v > 0xFFFFFFFFll) fail(e->line, di.name, std::string(k) + " out of range");
    return static_cast<uint32_t>(v);
  };
  auto flag = [&](const char* k) {
    const Entry* e = di.get(lower(k));
    if (e == nullptr) return false;
    const int64_t v = number(di, *e);
    if (v != 0 && v != 1) fail(e->line, di.name, std::string(k) + " must be 0 or 1");
    return v == 1;
  };
  EdsDeviceInfo& d = eds.device_info;
  d.vendor_name = text("VendorName");
  d.vendor_number = u32("VendorNumber");
  d.product_name = text("ProductName");
  d.product_number = u32("ProductNumber");
  d.revision_number = u32("RevisionNumber");
  d.order_code = text("OrderCode");
  for (const unsigned kbit : {10u, 20u, 50u, 125u, 250u, 500u, 800u, 1000u}) {
    const std::string k = "BaudRate_" + std::to_string(kbit);
    if (flag(k.c_str())) d.baud_rates_kbit.push_back(kbit);
  }
  d.simple_boot_up_master = flag("SimpleBootUpMaster");
  d.simple_boot_up_slave = flag("SimpleBootUpSlave");
  d.lss_supported = flag("LSS_Supported");
  const Entry& gran = required_key(di, "granularity", "Granularity");
  d.granularity = static_cast<unsigned>(number(di, gran));
  const Entry& nrx = required_key(di, "nrofrxpdo", "NrOfRXPDO");
  const Entry& ntx = required_key(di, "nroftxpdo", "NrOfTXPDO");
  d.nr_rx_pdo = static_cast<unsigned>(number(di, nrx));
  d.nr_tx_pdo = static_cast<unsigned>(number(di, ntx));

  if (const Section* c = section("comments")) {
    const int64_t n = number(*c, required_key(*c, "lines", "Lines"));
    for (int64_t i = 1; i <= n; ++i) {
      const Entry* e = c->get("line" + std::to_string(i));
      if (e == nullptr) fail(c->line, c->name, "missing Line" + std::to_string(i));
      eds.comments.push_back(e->value);
    }
  }

  read_list("mandatoryobjects", "MandatoryObjects", eds.mandatory_objects, true);
  read_list("optionalobjects", "OptionalObjects", eds.optional_objects, false);
  read_list("manufacturerobjects", "ManufacturerObjects", eds.manufacturer_objects, false);
  const Section& mand = *section("mandatoryobjects");
  for (const uint16_t m : {uint16_t{0x1000}, uint16_t{0x1001}, uint16_t{0x1018}}) {
    if (std::find(eds.mandatory_objects.begin(), eds.mandatory_objects.end(), m) ==
        eds.mandatory_objects.end()) {
      fail(mand.line, mand.name, "object 0x" + hex4(m) + " must be listed as mandatory");
    }
  }

  // Object sections, grouped by index.
  std::map<uint16_t, const Section*> objects;
  std::map<uint16_t, std::map<int, const Section*>> subs;
  for (const auto& s : sections_) {
    uint16_t index = 0;
    int sub = 0;
    if (!object_section(lower(s.name), index, sub)) continue;
    if (sub < 0) {
      objects[index] = &s;
    } else {
      if (subs[index].count(sub) != 0) {
        fail(s.line, s.name, "sub-index given twice (first in [" + subs[index][sub]->name + "])");
      }
      subs[index][sub] = &s;
    }
  }
  for (const auto& [index, s] : objects) {
    if (listed_.count(index) == 0) {
      fail(s->line, s->name,
           "object section not listed in [MandatoryObjects], "
           "[OptionalObjects] or [ManufacturerObjects]");
    }
  }
  for (const auto& [index, m] : subs) {
    if (objects.count(index) == 0) {
      fail(m.begin()->second->line, m.begin()->second->name,
           "sub-object without object section [" + hex4(index) + "]");
    }
  }

  unsigned n_rpdo = 0, n_tpdo = 0;
  for (const auto& [index, s] : objects) {
    EdsObject o;
    o.index = index;
    o.section = s->name;
    o.line = s->line;
    o.name = required_key(*s, "parametername", "ParameterName").value;
    int64_t ot = 7;
    if (const Entry* e = s->get("objecttype")) ot = number(*s, *e);
    switch (ot) {
      case 0x2:
        o.type = ObjectType::domain;
        break;
      case 0x7:
        o.type = ObjectType::var;
        break;
      case 0x8:
        o.type = ObjectType::array;
        break;
      case 0x9:
        o.type = ObjectType::record;
        break;
      default:
        fail(s->get("objecttype")->line, s->name,
             "unsupported ObjectType " + s->get("objecttype")->value);
    }
    if (const Entry* e = s->get("compactsubobj"); e != nullptr && number(*s, *e) != 0) {
      fail(e->line, s->name, "CompactSubObj is not supported: list the sub-objects");
    }
    const auto sit = subs.find(index);
    if (o.type == ObjectType::var || o.type == ObjectType::domain) {
      if (sit != subs.end()) {
        fail(sit->second.begin()->second->line, sit->second.begin()->second->name,
             "a VAR object has no sub-sections");
      }
      if (o.type == ObjectType::domain && s->get("datatype") == nullptr) {
        fail(s->line, s->name, "missing key DataType");
      }
      o.subs.push_back(read_sub(*s, 0));
    } else {
      const Entry& sn = required_key(*s, "subnumber", "SubNumber");
      const int64_t n = number(*s, sn);
      const std::size_t have = sit == subs.end() ? 0 : sit->second.size();
      if (n < 1 || static_cast<std::size_t>(n) != have) {
        fail(sn.line, s->name,
             "SubNumber=" + sn.value + " but " + std::to_string(have) + " sub-sections [" +
                 hex4(index) + "subN]");
      }
      if (sit->second.count(0) == 0)
        fail(s->line, s->name, "missing sub-section [" + hex4(index) + "sub0]");
      for (const auto& [sub, ss] : sit->second) {
        if (sub > 0xFF) fail(ss->line, ss->name, "sub-index above 0xFF");
        o.subs.push_back(read_sub(*ss, static_cast<uint8_t>(sub)));
      }
    }
    if (index >= 0x1400 && index <= 0x15FF) ++n_rpdo;
    if (index >= 0x1800 && index <= 0x19FF) ++n_tpdo;
    eds.objects.push_back(std::move(o));
  }
  if (n_rpdo != d.nr_rx_pdo) {
    fail(nrx.line, di.name,
         "NrOfRXPDO=" + nrx.value + " but " + std::to_string(n_rpdo) +
             " RPDO communication objects (0x1400..)");
  }
  if (n_tpdo != d.nr_tx_pdo) {
    fail(ntx.line, di.name,
         "NrOfTXPDO=" + ntx.value + " but " + std::to_string(n_tpdo) +
             " TPDO communication objects (0x1800..)");
  }
  return eds;
}

[[noreturn]] void value_fail(const Eds& eds, const EdsSubObject& s, int line,
                             const std::string& msg) {
  throw EdsError(eds.file, line, s.section, msg);
}

std::optional<double> limit_value(const Eds& eds, const EdsSubObject& s, const std::string& text,
                                  int line, uint8_t node_id) {
  if (text.empty()) return std::nullopt;
  if (s.type == DataType::real32) {
    double d = 0;
    if (!parse_real(text, d)) value_fail(eds, s, line, "bad limit '" + text + "'");
    return d;
  }
  int64_t v = 0;
  if (!parse_eds_integer(text, node_id, v)) value_fail(eds, s, line, "bad limit '" + text + "'");
  if (!encode_integer(s.type, v)) {
    value_fail(eds, s, line,
               "limit " + text + " does not fit " + std::string(data_type_name(s.type)));
  }
  return static_cast<double>(v);
}

std::vector<uint8_t> default_bytes(const Eds& eds, const EdsSubObject& s, uint8_t node_id) {
  const std::string& t = s.default_value;
  switch (s.type) {
    case DataType::visible_string:
    case DataType::domain:
      return std::vector<uint8_t>(t.begin(), t.end());
    case DataType::octet_string: {
      std::vector<uint8_t> b;
      if (!parse_octets(t, b))
        value_fail(eds, s, s.default_line, "bad OCTET_STRING default '" + t + "'");
      return b;
    }
    case DataType::real32: {
      if (t.empty()) return std::vector<uint8_t>(4, 0);
      double d = 0;
      if (!parse_real(t, d)) value_fail(eds, s, s.default_line, "bad DefaultValue '" + t + "'");
      return *encode_numeric(DataType::real32, d);
    }
    default: {
      if (t.empty()) return std::vector<uint8_t>(type_size(s.type), 0);
      int64_t v = 0;
      if (!parse_eds_integer(t, node_id, v)) {
        value_fail(eds, s, s.default_line, "bad DefaultValue '" + t + "'");
      }
      auto b = encode_integer(s.type, v);
      if (!b) {
        value_fail(eds, s, s.default_line,
                   "DefaultValue " + t + " does not fit " + std::string(data_type_name(s.type)));
      }
      return *b;
    }
  }
}

std::string sub_name(uint16_t index, uint8_t sub) {
  return "0x" + hex4(index) + "sub" + std::to_string(sub);
}

std::string limit_text(const std::optional<double>& v) {
  if (!v) return "none";
  std::ostringstream s;
  s << *v;
  return s.str();
}

std::string bytes_text(std::span<const uint8_t> b) {
  std::string r;
  char buf[4];
  for (const uint8_t x : b) {
    std::snprintf(buf, sizeof buf, "%02X", static_cast<unsigned>(x));
    r += buf;
  }
  return r.empty() ? "(empty)" : r;
}

}  // namespace

EdsError::EdsError(std::string file, int line, std::string section, const std::string& message)
    : std::runtime_error(where_text(file, line, section) + " " + message),
      file_(std::move(file)),
      line_(line),
      section_(std::move(section)) {}

const EdsObject* Eds::find(uint16_t index) const noexcept {
  for (const auto& o : objects) {
    if (o.index == index) return &o;
  }
  return nullptr;
}

bool parse_eds_integer(std::string_view text, uint8_t node_id, int64_t& out) {
  text = trim(text);
  if (text.empty()) return false;
  int64_t sum = 0;
  std::size_t pos = 0;
  bool first = true;
  while (pos <= text.size()) {
    const std::size_t plus = text.find('+', pos);
    std::string_view term =
        trim(text.substr(pos, plus == std::string_view::npos ? text.size() - pos : plus - pos));
    pos = plus == std::string_view::npos ? text.size() + 1 : plus + 1;
    bool neg = false;
    if (first && !term.empty() && term[0] == '-') {
      neg = true;
      term = trim(term.substr(1));
    }
    first = false;
    int64_t v = 0;
    if (lower(term) == "$nodeid") {
      v = node_id;
    } else if (!parse_unsigned_term(term, v)) {
      return false;
    }
    sum += neg ? -v : v;
  }
  out = sum;
  return true;
}

Eds parse_eds_text(std::string_view text, const std::string& file_name) {
  return Parser(text, file_name).run();
}

Eds parse_eds(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw EdsError(path.string(), 0, "", "cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_eds_text(ss.str(), path.string());
}

ObjectDictionary build_object_dictionary(const Eds& eds, uint8_t node_id) {
  ObjectDictionary od;
  for (const auto& o : eds.objects) {
    std::vector<SubObjectSpec> specs;
    for (const auto& s : o.subs) {
      SubObjectSpec spec;
      spec.sub = s.sub;
      spec.name = s.name;
      spec.type = s.type;
      spec.access = s.access;
      spec.pdo_mappable = s.pdo_mapping;
      spec.default_value = default_bytes(eds, s, node_id);
      spec.low_limit = limit_value(eds, s, s.low_limit, s.low_line, node_id);
      spec.high_limit = limit_value(eds, s, s.high_limit, s.high_line, node_id);
      specs.push_back(std::move(spec));
    }
    try {
      od.add(o.index, o.name, o.type, std::move(specs));
    } catch (const std::invalid_argument& e) {
      throw EdsError(eds.file, o.line, o.section, e.what());
    }
  }
  return od;
}

ObjectDictionary load_object_dictionary(const std::filesystem::path& path, uint8_t node_id) {
  return build_object_dictionary(parse_eds(path), node_id);
}

std::vector<std::string> check_against_eds(const ObjectDictionary& od, const Eds& eds,
                                           uint8_t node_id) {
  std::vector<std::string> diff;
  const ObjectDictionary ref = build_object_dictionary(eds, node_id);
  for (const auto& ro : ref.objects()) {
    const Object* o = od.find_object(ro.index());
    if (o == nullptr) {
      diff.push_back("0x" + hex4(ro.index()) + ": in the EDS but not in the dictionary");
      continue;
    }
    if (o->type() != ro.type()) {
      diff.push_back("0x" + hex4(ro.index()) + ": ObjectType: EDS 0x" +
                     std::to_string(static_cast<int>(ro.type())) + ", dictionary 0x" +
                     std::to_string(static_cast<int>(o->type())));
    }
    for (const auto& rs : ref.subs_of(ro)) {
      const std::string n = sub_name(rs.index(), rs.sub());
      const SubObject* s = od.find(rs.index(), rs.sub());
      if (s == nullptr) {
        diff.push_back(n + ": in the EDS but not in the dictionary");
        continue;
      }
      if (s->type() != rs.type()) {
        diff.push_back(n + ": DataType: EDS " + std::string(data_type_name(rs.type())) +
                       ", dictionary " + std::string(data_type_name(s->type())));
        continue;
      }
      if (s->access() != rs.access()) {
        diff.push_back(n + ": AccessType: EDS " + std::string(access_name(rs.access())) +
                       ", dictionary " + std::string(access_name(s->access())));
      }
      if (s->pdo_mappable() != rs.pdo_mappable()) {
        diff.push_back(n + ": PDOMapping: EDS " + std::to_string(rs.pdo_mappable()) +
                       ", dictionary " + std::to_string(s->pdo_mappable()));
      }
      const auto a = s->default_value();
      const auto b = rs.default_value();
      if (!std::equal(a.begin(), a.end(), b.begin(), b.end())) {
        diff.push_back(n + ": DefaultValue: EDS " + bytes_text(b) + ", dictionary " +
                       bytes_text(a));
      }
      if (s->low_limit() != rs.low_limit()) {
        diff.push_back(n + ": LowLimit: EDS " + limit_text(rs.low_limit()) + ", dictionary " +
                       limit_text(s->low_limit()));
      }
      if (s->high_limit() != rs.high_limit()) {
        diff.push_back(n + ": HighLimit: EDS " + limit_text(rs.high_limit()) + ", dictionary " +
                       limit_text(s->high_limit()));
      }
    }
    for (const auto& s : od.subs_of(*o)) {
      if (ref.find(s.index(), s.sub()) == nullptr) {
        diff.push_back(sub_name(s.index(), s.sub()) + ": in the dictionary but not in the EDS");
      }
    }
  }
  for (const auto& o : od.objects()) {
    if (ref.find_object(o.index()) == nullptr) {
      diff.push_back("0x" + hex4(o.index()) + ": in the dictionary but not in the EDS");
    }
  }
  return diff;
}

}  // namespace hil::canopen
