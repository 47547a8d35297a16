#include "codec.h"

#include <algorithm>
#include <cstring>

namespace fovea::iscan {

size_t encode(std::span<const int16_t> words, std::span<uint8_t> out) {
    size_t need = record_bytes(words.size());
    if (out.size() < need) return 0;
    out[0] = out[1] = kHeader;
    for (size_t k = 0; k < words.size(); ++k) {
        uint16_t u = uint16_t(words[k]);
        out[2 + 2 * k] = uint8_t(u & 0xff);
        out[3 + 2 * k] = uint8_t(u >> 8);
    }
    return need;
}

bool known_word(std::string_view n) {
    static constexpr std::string_view kNames[] = {
        "pupil_h", "pupil_v", "cr_h", "cr_v", "pcr_h", "pcr_v", "por_h", "por_v", "pupil_d",
        "pupil_h2", "pupil_v2", "cr_h2", "cr_v2", "pcr_h2", "pcr_v2", "por_h2", "por_v2", "pupil_d2"};
    return std::find(std::begin(kNames), std::end(kNames), n) != std::end(kNames);
}

bool parse_word_list(std::string_view text, std::vector<std::string>& out, std::string* err) {
    out.clear();
    size_t i = 0;
    while (i <= text.size()) {
        size_t j = text.find(',', i);
        if (j == std::string_view::npos) j = text.size();
        std::string_view name = text.substr(i, j - i);
        while (!name.empty() && name.front() == ' ') name.remove_prefix(1);
        while (!name.empty() && name.back() == ' ') name.remove_suffix(1);
        if (name.empty()) {
            if (err) *err = "empty word name in the word list";
            return false;
        }
        for (char c : name)
            if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) {
                if (err) *err = "word names may hold only letters, digits and '_'";
                return false;
            }
        out.emplace_back(name);
        if (out.size() > kMaxWords) {
            if (err) *err = "more than 32 words";
            return false;
        }
        i = j + 1;
    }
    return true;
}

Decoder::Decoder(size_t n_words, int64_t gap_ns)
    : n_(std::clamp<size_t>(n_words, 1, kMaxWords)), len_(record_bytes(n_)), cap_(2 * len_ + 2),
      gap_ns_(gap_ns), buf_(cap_), t_(cap_), gapflag_(cap_) {
    out_.n = uint8_t(n_);
}

void Decoder::push(uint8_t b, int64_t t, bool after_gap) {
    if (size_ == cap_) drop(1, true); // cannot happen with step() after each push; bound anyway
    buf_[size_] = b;
    t_[size_] = t;
    gapflag_[size_] = after_gap;
    ++size_;
}

void Decoder::drop(size_t k, bool garbage) {
    k = std::min(k, size_);
    if (garbage) st_.garbage_bytes += k;
    std::memmove(buf_.data(), buf_.data() + k, size_ - k);
    std::memmove(t_.data(), t_.data() + k, (size_ - k) * sizeof(int64_t));
    std::memmove(gapflag_.data(), gapflag_.data() + k, size_ - k);
    size_ -= k;
}

// True when the record at p contains an idle gap: a chunk after one starts
// inside it, or its bytes took longer than a gap to arrive (late reads can
// hide the gap itself, not the time it took).
bool Decoder::straddles(size_t p) const {
    if (gap_ns_ <= 0) return false;
    for (size_t i = p + 1; i < p + len_; ++i)
        if (gapflag_[i]) return true;
    return t_[p + len_ - 1] - t_[p] >= gap_ns_;
}

void Decoder::emit(size_t p) {
    bool any = false;
    for (size_t k = 0; k < n_; ++k) {
        uint16_t u = uint16_t(buf_[p + 2 + 2 * k] | (buf_[p + 3 + 2 * k] << 8));
        out_.w[k] = int16_t(u);
        any = any || u != 0;
    }
    out_.valid = any;
    out_.t_ns = t_[p];
    ++st_.records;
}

bool Decoder::step(bool more) {
    if (locked_) {
        if (size_ < len_) return false;
        // Bytes of the same read follow: decide with the next header in view.
        if (more && size_ < len_ + 2) return false;
        // A record that straddles an idle gap may be short a byte (the tail
        // came from the next record): only the next header can clear it.
        bool spans_gap = straddles(0);
        // Bytes arrive one by one from a UART: a record short a byte is
        // completed by the next record's first byte, a 0x44, often in the
        // same read (a late read hides the idle gap before it). Such an end
        // waits for proof too; a real last word rarely ends in 0x44.
        if ((spans_gap || buf_[len_ - 1] == kHeader) && size_ < len_ + 2) return false;
        bool next_ok = size_ < len_ + 2 || header_at(len_) || (gap_ns_ > 0 && gapflag_[len_] && !spans_gap);
        if (header_at(0) && next_ok) {
            emit(0);
            drop(len_, false);
            return true;
        }
        locked_ = false;
        ++st_.resyncs;
        drop(1, true);
    }
    // Hunting.
    while (size_ >= 2) {
        size_t p = 0;
        while (p + 1 < size_ && !header_at(p)) ++p;
        if (p) drop(p, true);
        if (size_ < 2 || !header_at(0)) return false;
        // The timing rule: a record alone between two idle gaps. The byte
        // after it must have come after a gap too: a late read can hold the
        // end of one record and the start of the next with no gap between.
        if (gap_ns_ > 0 && gapflag_[0] && size_ >= len_ && !straddles(0) && buf_[len_ - 1] != kHeader) {
            if (size_ == len_) return false; // wait for the next byte
            if (gapflag_[len_]) {
                locked_ = true;
                emit(0);
                drop(len_, false);
                return true;
            }
        }
        if (size_ < len_ + 2) {
            return false; // not enough to confirm yet
        } else if (header_at(len_)) {
            locked_ = true;
            emit(0);
            drop(len_, false);
            return true;
        }
        drop(1, true);
    }
    return false;
}

} // namespace fovea::iscan
