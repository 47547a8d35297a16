#include "connection_limits.h"

#include <fmt/format.h>

namespace fovea {

std::string ConnectionSlots::take(const Peer& peer) {
    if (used_ >= limits_.max_total) return fmt::format("too many {} connections ({})", what_, limits_.max_total);
    size_t& mine = per_uid_[peer.uid];
    if (mine >= limits_.max_per_uid)
        return fmt::format("too many {} connections from uid {} ({} at most per uid)", what_, peer.uid,
                           limits_.max_per_uid);
    ++mine;
    ++used_;
    return {};
}

void ConnectionSlots::give_back(const Peer& peer) {
    auto it = per_uid_.find(peer.uid);
    if (it == per_uid_.end() || it->second == 0) return;
    if (--it->second == 0) per_uid_.erase(it);
    --used_;
}

} // namespace fovea
