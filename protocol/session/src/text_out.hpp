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
// A value that crossed the wire as float32 (commands: set-points, gains, heights), as the
// double nearest to the float's shortest decimal, so the exports print 1.3 and not its
// binary expansion 1.2999999523162842. Values that are not float32 values come back as
// they are (the text still reads back to the same float).
double asTypedFloat(double v);

}  // namespace pingpose::session
