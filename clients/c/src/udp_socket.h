// The socket every libfovea UDP client opens (subscriber, clock sync, stream
// listing): connected to the daemon's address, so that only its datagrams
// arrive and send() needs no address.
#pragma once

#include <cstdint>
#include <string>

namespace fovea::client {

// host NULL = 127.0.0.1, port 0 = FOVEA_UDP_DEFAULT_PORT. Sets fd and where
// ("host:port", for messages); what names the caller in errors.
int udp_connect(const char* host, uint16_t port, const char* what, int& fd, std::string& where);

// A nonce for matching replies to requests.
uint64_t random_nonce();

} // namespace fovea::client
