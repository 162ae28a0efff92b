// Escaping text for XML and HTML output (the SVG drawings, the ISOXML export, the problem-type
// pages). Engine-free, api-internal.
#pragma once

#include <string>
#include <string_view>

namespace furrow::api {

// `text` safe as XML or HTML element text and as a quoted attribute value: markup characters
// and both quotes as entities; tab, newline and carriage return as character references (an XML
// reader would turn them into spaces inside an attribute); the other control characters, which
// XML 1.0 cannot carry, as U+FFFD.
std::string EscapeMarkup(std::string_view text);

}  // namespace furrow::api
