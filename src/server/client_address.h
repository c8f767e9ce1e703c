#pragma once

// Who a request comes from when reverse proxies (load balancers) stand in front of the server:
// address ranges, and the client an X-Forwarded-For header names (docs/api.md, *Behind a
// proxy*). Used by http_server.cpp and guarded_server.cpp only.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace coactive::detail {

/// An IPv4 or IPv6 address with a prefix length: "10.0.0.0/8", "::1", "192.168.1.7/32".
/// IPv4-mapped IPv6 addresses (::ffff:a.b.c.d) are read as the IPv4 address.
struct AddressRange {
  bool v6 = false;
  std::array<std::uint8_t, 16> bytes{};
  int prefix = 0;

  /// The range `text` names, or nothing when it names none.
  static std::optional<AddressRange> parse(const std::string& text);
  bool contains(const std::string& address) const;
};

/// The ranges of `texts`.
/// @throws std::invalid_argument naming the first text that is not an address or a range
std::vector<AddressRange> parse_ranges(const std::vector<std::string>& texts);

bool in_any(const std::vector<AddressRange>& ranges, const std::string& address);

/// The client of a request whose connection comes from `peer`: `peer` itself unless it is a
/// trusted proxy and `forwarded_for` (the X-Forwarded-For header, entries separated by
/// commas, the nearest proxy's last) names someone; then the rightmost entry that is not a
/// trusted proxy (entries further left are whatever the client wrote), or the leftmost when
/// every entry is one. An entry is taken as its address without a port; one that is no
/// address is taken verbatim (the proxy wrote it).
std::string forwarded_client(const std::string& peer, const std::string& forwarded_for,
                             const std::vector<AddressRange>& trusted);

/// The entries of a comma-separated header value ("gzip, br", "1.2.3.4, 10.0.0.1"), each
/// trimmed of spaces and tabs, empty ones left out.
std::vector<std::string> header_list(const std::string& value);

/// The last entry of a header a proxy appends to (X-Forwarded-Host), trimmed; empty when none.
std::string last_entry(const std::string& header);

}  // namespace coactive::detail
