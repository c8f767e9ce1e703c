#include "client_address.h"

#include <arpa/inet.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace coactive::detail {
namespace {

std::string trimmed(const std::string& text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  return text.substr(first, text.find_last_not_of(" \t") - first + 1);
}

/// The address of `text` (IPv4, IPv6, IPv6 in brackets), its IPv4-mapped form read as IPv4.
std::optional<AddressRange> address_of(const std::string& text) {
  AddressRange a;
  std::string bare = text;
  if (bare.size() > 2 && bare.front() == '[' && bare.back() == ']') bare = bare.substr(1, bare.size() - 2);
  in_addr v4{};
  in6_addr v6{};
  if (inet_pton(AF_INET, bare.c_str(), &v4) == 1) {
    std::memcpy(a.bytes.data(), &v4, 4);
    a.prefix = 32;
    return a;
  }
  if (inet_pton(AF_INET6, bare.c_str(), &v6) != 1) return std::nullopt;
  static const std::uint8_t mapped[12] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xff, 0xff};
  if (std::memcmp(v6.s6_addr, mapped, 12) == 0) {
    std::memcpy(a.bytes.data(), v6.s6_addr + 12, 4);
    a.prefix = 32;
    return a;
  }
  a.v6 = true;
  std::memcpy(a.bytes.data(), v6.s6_addr, 16);
  a.prefix = 128;
  return a;
}

/// An X-Forwarded-For entry without its port: "1.2.3.4:80" -> "1.2.3.4", "[::1]:80" -> "::1".
std::string without_port(const std::string& entry) {
  if (entry.size() > 1 && entry.front() == '[') {
    const auto close = entry.find(']');
    if (close != std::string::npos) return entry.substr(1, close - 1);
  }
  const auto colon = entry.find(':');
  if (colon != std::string::npos && entry.find(':', colon + 1) == std::string::npos) return entry.substr(0, colon);
  return entry;
}

/// The address's canonical text (so that ::ffff:1.2.3.4 and 1.2.3.4 are one client), or the
/// text itself when it is no address.
std::string canonical(const std::string& text) {
  const auto a = address_of(text);
  if (!a) return text;
  char out[INET6_ADDRSTRLEN] = {};
  inet_ntop(a->v6 ? AF_INET6 : AF_INET, a->bytes.data(), out, sizeof(out));
  return out;
}

}  // namespace

std::optional<AddressRange> AddressRange::parse(const std::string& text) {
  const auto slash = text.find('/');
  auto range = address_of(trimmed(text.substr(0, slash)));
  if (!range) return std::nullopt;
  if (slash == std::string::npos) return range;
  const std::string digits = text.substr(slash + 1);
  // An IPv4-mapped address (read as IPv4) counts its prefix in IPv6 bits:
  // ::ffff:10.0.0.0/104 is 10.0.0.0/8; one of fewer than 96 bits reaches beyond the mapped
  // addresses and is not taken.
  const bool mapped = !range->v6 && text.find(':') != std::string::npos;
  const int most = range->v6 || mapped ? 128 : 32;
  if (digits.empty() || digits.size() > 3 || digits.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  const int prefix = std::stoi(digits);
  if (prefix > most) return std::nullopt;
  range->prefix = mapped ? prefix - 96 : prefix;
  if (range->prefix < 0) return std::nullopt;
  return range;
}

bool AddressRange::contains(const std::string& address) const {
  const auto a = address_of(address);
  if (!a || a->v6 != v6) return false;
  const int whole = prefix / 8, rest = prefix % 8;
  if (!std::equal(bytes.begin(), bytes.begin() + whole, a->bytes.begin())) return false;
  if (rest == 0) return true;
  const auto mask = static_cast<std::uint8_t>(0xff << (8 - rest));
  return (bytes[whole] & mask) == (a->bytes[whole] & mask);
}

std::vector<AddressRange> parse_ranges(const std::vector<std::string>& texts) {
  std::vector<AddressRange> ranges;
  for (const std::string& text : texts) {
    const auto range = AddressRange::parse(text);
    if (!range)
      throw std::invalid_argument("'" + text + "' is not an IP address or a range (ADDRESS/PREFIX, as 10.0.0.0/8)");
    ranges.push_back(*range);
  }
  return ranges;
}

bool in_any(const std::vector<AddressRange>& ranges, const std::string& address) {
  return std::any_of(ranges.begin(), ranges.end(), [&](const AddressRange& r) { return r.contains(address); });
}

std::vector<std::string> header_list(const std::string& value) {
  std::vector<std::string> entries;
  std::size_t start = 0;
  while (start <= value.size()) {
    const auto comma = std::min(value.find(',', start), value.size());
    std::string entry = trimmed(value.substr(start, comma - start));
    if (!entry.empty()) entries.push_back(std::move(entry));
    start = comma + 1;
  }
  return entries;
}

std::string forwarded_client(const std::string& peer, const std::string& forwarded_for,
                             const std::vector<AddressRange>& trusted) {
  if (forwarded_for.empty() || !in_any(trusted, peer)) return peer;
  std::vector<std::string> entries = header_list(forwarded_for);
  for (std::string& entry : entries) entry = without_port(entry);
  if (entries.empty()) return peer;
  for (auto it = entries.rbegin(); it != entries.rend(); ++it)
    if (!in_any(trusted, *it)) return canonical(*it);
  return canonical(entries.front());
}

std::string last_entry(const std::string& header) {
  const std::vector<std::string> entries = header_list(header);
  return entries.empty() ? "" : entries.back();
}

}  // namespace coactive::detail
