#include "sessions/xdf/xml.h"

#include "sessions/xdf/format.h"

#include <expat.h>

#include <climits>
#include <memory>

namespace fovea::xdf {

const XmlNode *XmlNode::child(std::string_view n) const
{
    for (const XmlNode &c : children)
        if (c.name == n) return &c;
    return nullptr;
}

const XmlNode *XmlNode::find(std::string_view path) const
{
    const XmlNode *node = this;
    while (node && !path.empty()) {
        const size_t slash = path.find('/');
        node = node->child(path.substr(0, slash));
        path = slash == std::string_view::npos ? std::string_view{} : path.substr(slash + 1);
    }
    return node;
}

std::string XmlNode::text_at(std::string_view path, std::string_view fallback) const
{
    const XmlNode *n = find(path);
    return n ? n->text : std::string(fallback);
}

namespace {

// Deeper than this is refused: the tree is destroyed recursively, and a
// million nested elements (7 MB of header) overflowed the stack. Stream
// descriptions nest a handful of levels.
constexpr size_t kMaxDepth = 128;

struct Builder {
    XML_Parser parser;
    XmlNode root;
    std::vector<XmlNode *> stack;
    bool too_deep = false; // parsing stopped: the handlers expat still calls do nothing
};

void trim(std::string &s)
{
    const auto ws = " \t\r\n";
    const size_t b = s.find_first_not_of(ws);
    if (b == std::string::npos) {
        s.clear();
        return;
    }
    s = s.substr(b, s.find_last_not_of(ws) - b + 1);
}

void on_start(void *ud, const XML_Char *name, const XML_Char **)
{
    auto *b = static_cast<Builder *>(ud);
    if (b->too_deep) return;
    if (b->stack.size() >= kMaxDepth) {
        b->too_deep = true;
        XML_StopParser(b->parser, XML_FALSE);
        return;
    }
    XmlNode *node;
    if (b->stack.empty()) {
        node = &b->root;
    } else {
        b->stack.back()->children.emplace_back();
        node = &b->stack.back()->children.back();
    }
    node->name = name;
    b->stack.push_back(node);
}

void on_end(void *ud, const XML_Char *)
{
    auto *b = static_cast<Builder *>(ud);
    if (b->too_deep) return;
    trim(b->stack.back()->text);
    b->stack.pop_back();
}

void on_text(void *ud, const XML_Char *s, int len)
{
    auto *b = static_cast<Builder *>(ud);
    if (!b->too_deep && !b->stack.empty()) b->stack.back()->text.append(s, static_cast<size_t>(len));
}

} // namespace

XmlNode parse_xml(std::string_view xml)
{
    std::unique_ptr<XML_ParserStruct, decltype(&XML_ParserFree)> p(XML_ParserCreate("UTF-8"), XML_ParserFree);
    if (!p) throw Error("XML: out of memory");
    if (xml.size() > size_t(INT_MAX)) throw Error("XML of " + std::to_string(xml.size()) + " bytes is too long");
    Builder b;
    b.parser = p.get();
    XML_SetUserData(p.get(), &b);
    XML_SetElementHandler(p.get(), on_start, on_end);
    XML_SetCharacterDataHandler(p.get(), on_text);
    const bool parsed = XML_Parse(p.get(), xml.data(), static_cast<int>(xml.size()), 1) != XML_STATUS_ERROR;
    if (!parsed && b.too_deep)
        throw Error("XML line " + std::to_string(XML_GetCurrentLineNumber(p.get())) + ": elements nested deeper than " +
                    std::to_string(kMaxDepth));
    if (!parsed)
        throw Error(std::string("XML line ") + std::to_string(XML_GetCurrentLineNumber(p.get())) + " column " +
                    std::to_string(XML_GetCurrentColumnNumber(p.get())) + ": " +
                    XML_ErrorString(XML_GetErrorCode(p.get())));
    return std::move(b.root);
}

} // namespace fovea::xdf
