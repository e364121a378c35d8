// A small DBC reader: BO_ and SG_ lines (Intel byte order only, which is all the protocol uses),
// the VFrameFormat and E2EDataID message attributes. Independent of the codec so that tests/can
// can check one against the other; `btdmp can-check` checks logged frames against it.
#pragma once

#include <cmath>
#include <cstdint>
#include <fstream>
#include <istream>
#include <map>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

namespace dbc {

struct Signal {
  std::string name;
  int start = 0;
  int length = 0;
  bool is_signed = false;
  double factor = 1;
  double offset = 0;
  double min = 0;
  double max = 0;
  std::string unit;
};

struct Message {
  std::uint32_t id = 0;
  std::string name;
  int len = 0;
  std::string sender;
  bool fd = false;
  int data_id = -1;  // E2EDataID attribute, -1 when absent
  std::vector<Signal> signals;

  const Signal& signal(const std::string& n) const {
    for (const Signal& s : signals)
      if (s.name == n) return s;
    throw std::runtime_error("DBC message " + name + " has no signal " + n);
  }
  bool has(const std::string& n) const {
    for (const Signal& s : signals)
      if (s.name == n) return true;
    return false;
  }
};

struct Database {
  std::map<std::uint32_t, Message> messages;

  const Message& by_name(const std::string& n) const {
    for (const auto& [id, m] : messages)
      if (m.name == n) return m;
    throw std::runtime_error("DBC has no message " + n);
  }
};

// `path` names the text in errors.
inline Database parse(std::istream& in, const std::string& path) {
  static const std::regex bo(R"re(^BO_\s+(\d+)\s+(\w+)\s*:\s*(\d+)\s+(\w+)\s*$)re");
  static const std::regex sg(
      R"re(^\s+SG_\s+(\w+)\s*:\s*(\d+)\|(\d+)@([01])([+-])\s*\(([^,]+),([^)]+)\)\s*)re"
      R"re(\[([^|]+)\|([^\]]+)\]\s*"([^"]*)"\s*(\S*)\s*$)re");
  static const std::regex attr(R"re(^BA_\s+"(\w+)"\s+BO_\s+(\d+)\s+(\d+)\s*;\s*$)re");
  Database db;
  Message* current = nullptr;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::string where = path + ":" + std::to_string(number) + ": ";
    std::smatch m;
    if (std::regex_match(line, m, bo)) {
      Message msg;
      msg.id = static_cast<std::uint32_t>(std::stoul(m[1]));
      msg.name = m[2];
      msg.len = std::stoi(m[3]);
      msg.sender = m[4];
      if (db.messages.count(msg.id)) throw std::runtime_error(where + "duplicate message id");
      current = &(db.messages[msg.id] = msg);
    } else if (line.rfind(" SG_", 0) == 0) {
      if (!std::regex_match(line, m, sg)) throw std::runtime_error(where + "malformed SG_");
      if (current == nullptr) throw std::runtime_error(where + "SG_ outside a BO_");
      if (m[4] != "1") throw std::runtime_error(where + "Motorola byte order not supported");
      Signal s;
      s.name = m[1];
      s.start = std::stoi(m[2]);
      s.length = std::stoi(m[3]);
      s.is_signed = m[5] == "-";
      s.factor = std::stod(m[6]);
      s.offset = std::stod(m[7]);
      s.min = std::stod(m[8]);
      s.max = std::stod(m[9]);
      s.unit = m[10];
      current->signals.push_back(s);
    } else if (std::regex_match(line, m, attr)) {
      auto it = db.messages.find(static_cast<std::uint32_t>(std::stoul(m[2])));
      if (it == db.messages.end()) throw std::runtime_error(where + "attribute of unknown message");
      if (m[1] == "VFrameFormat")
        it->second.fd = std::stoi(m[3]) == 14;
      else if (m[1] == "E2EDataID")
        it->second.data_id = std::stoi(m[3]);
    } else if (line.empty()) {
      current = nullptr;
    }
  }
  return db;
}

inline Database parse(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open DBC " + path);
  return parse(in, path);
}

// Intel (little-endian) bit field, start = least significant bit.
inline std::uint64_t raw(const std::uint8_t* data, const Signal& s) {
  std::uint64_t v = 0;
  for (int i = 0; i < s.length; ++i) {
    const int bit = s.start + i;
    v |= static_cast<std::uint64_t>((data[bit / 8] >> (bit % 8)) & 1) << i;
  }
  return v;
}

inline std::int64_t signed_raw(const std::uint8_t* data, const Signal& s) {
  const std::uint64_t v = raw(data, s);
  if (s.is_signed && ((v >> (s.length - 1)) & 1))
    return static_cast<std::int64_t>(v) - (std::int64_t{1} << s.length);
  return static_cast<std::int64_t>(v);
}

inline double physical(const std::uint8_t* data, const Signal& s) {
  return static_cast<double>(signed_raw(data, s)) * s.factor + s.offset;
}

inline void set_raw(std::uint8_t* data, const Signal& s, std::uint64_t v) {
  for (int i = 0; i < s.length; ++i) {
    const int bit = s.start + i;
    const auto mask = static_cast<std::uint8_t>(1u << (bit % 8));
    data[bit / 8] =
        static_cast<std::uint8_t>(((v >> i) & 1) ? data[bit / 8] | mask : data[bit / 8] & ~mask);
  }
}

// Physical value -> nearest raw value (two's complement for signed signals).
inline void set_physical(std::uint8_t* data, const Signal& s, double value) {
  const auto r = static_cast<std::int64_t>(std::llround((value - s.offset) / s.factor));
  set_raw(data, s, static_cast<std::uint64_t>(r));
}

}  // namespace dbc
