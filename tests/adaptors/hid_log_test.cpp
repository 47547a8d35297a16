// The HID log's header (adaptors/hid/hid_log.h): the report descriptor and
// feature reports as hex, read back byte for byte in either case; an odd
// length (before: the last nibble silently dropped, a truncated descriptor)
// or a character that is not a hex digit is refused naming file, line and
// field.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "hid/hid_log.h"

using namespace fovea;
using namespace fovea::hid;

namespace {

struct TempLog {
    explicit TempLog(const std::string& header_lines)
        : path((std::filesystem::temp_directory_path() / ("fovea-hidlog-" + std::to_string(getpid()))).string()) {
        std::ofstream(path) << "# Fovea-Device-Log: 1\n# Device: hid\n# Transport: hid\n"
                            << header_lines << "0.000100000 < 10 00\n";
    }
    ~TempLog() { std::filesystem::remove(path); }
    std::string path;
};

// The error LogHidDevice gives for the log, or "" when it was accepted.
std::string refusal(const TempLog& log) {
    try {
        LogHidDevice d(log.path);
        return "";
    } catch (const std::runtime_error& e) {
        return e.what();
    }
}

} // namespace

TEST(HidLog, HeaderHexReadsBackInEitherCase) {
    TempLog log("# HID-Descriptor: 0512A1ff\n# HID-Feature-11: 11Ab\n");
    LogHidDevice d(log.path);
    EXPECT_EQ(d.report_descriptor(), (std::vector<uint8_t>{0x05, 0x12, 0xa1, 0xff}));
    uint8_t f[4] = {};
    ASSERT_EQ(d.get_feature(0x11, f), 2u);
    EXPECT_EQ(f[0], 0x11);
    EXPECT_EQ(f[1], 0xab);
}

TEST(HidLog, BadHeaderHexIsRefusedNamingFileLineAndField) {
    {
        TempLog log("# HID-Descriptor: 05120\n");
        EXPECT_EQ(refusal(log), log.path + ":4: header field HID-Descriptor: odd number of hex digits (5)");
    }
    {
        TempLog log("# HID-Descriptor: 0512\n# Name: x\n# HID-Feature-11: 11g0\n");
        EXPECT_EQ(refusal(log), log.path + ":6: header field HID-Feature-11: 'g' at byte 3 is not a hex digit");
    }
}
