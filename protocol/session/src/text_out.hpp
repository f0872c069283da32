#pragma once
// Text output of the exporters (internal) besides JSON (pingpose/common/json.hpp): CSV cells
// and base64. Appends to a caller-owned string so buffers are reused.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "pingpose/common/json.hpp"

namespace pingpose::session {

// A CSV cell: quoted (with doubled quotes) when it contains a comma, quote or line break.
void appendCsvText(std::string& out, std::string_view s);
void appendBase64(std::string& out, std::span<const std::uint8_t> bytes);

}  // namespace pingpose::session
