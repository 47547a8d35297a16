// A small read-only XML tree (expat underneath) for stream headers and
// footers: element names, their text, their children.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace fovea::xdf {

struct XmlNode {
    std::string name;
    std::string text; // the element's own character data, trimmed
    std::vector<XmlNode> children;

    const XmlNode *child(std::string_view name) const;
    // The text at a '/'-separated path of child names ("desc/fovea/config"),
    // or fallback when the path is absent.
    std::string text_at(std::string_view path, std::string_view fallback = {}) const;
    const XmlNode *find(std::string_view path) const;
};

// The root element; throws Error with expat's message, line and column.
XmlNode parse_xml(std::string_view xml);

} // namespace fovea::xdf
