// Writing one protocol vector: NAME.bin with its bytes and NAME.json with a
// description and the values read back from those bytes.
#pragma once

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace fovea::vectors {

using Bytes = std::vector<uint8_t>;

template <typename T>
Bytes bytes(const T& v) {
    Bytes b(sizeof v);
    std::memcpy(b.data(), &v, sizeof v);
    return b;
}

inline void append(Bytes& to, const Bytes& more) { to.insert(to.end(), more.begin(), more.end()); }

class VectorWriter {
public:
    explicit VectorWriter(std::string dir) : dir_(std::move(dir)) {}

    // json's keys follow "description", in their order.
    void write(const std::string& name, const std::string& what, const Bytes& bin,
               const nlohmann::ordered_json& j) const {
        nlohmann::ordered_json out;
        out["description"] = what;
        for (auto& [k, v] : j.items()) out[k] = v;
        const std::string stem = dir_ + "/" + name;
        std::ofstream b(stem + ".bin", std::ios::binary);
        b.write(reinterpret_cast<const char*>(bin.data()), long(bin.size()));
        std::ofstream j_out(stem + ".json");
        j_out << out.dump(2) << "\n";
        if (!b.flush() || !j_out.flush()) throw std::runtime_error("cannot write " + stem + ".bin and .json: " + std::strerror(errno));
    }

private:
    std::string dir_;
};

} // namespace fovea::vectors
