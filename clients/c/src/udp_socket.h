// The socket every libfovea UDP client opens (subscriber, clock sync, stream
// listing): connected to the daemon's address, so that only its datagrams
// arrive and send() needs no address; and the request/reply exchange the
// subscriber's handshake and the stream listing make on it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include "fovea_protocol.h"

namespace fovea::client {

// host NULL = 127.0.0.1, port 0 = FOVEA_UDP_DEFAULT_PORT. Sets fd and where
// ("host:port", for messages); what names the caller in errors.
int udp_connect(const char* host, uint16_t port, const char* what, int& fd, std::string& where);

// send() on the connected socket, once more when it reports an earlier
// datagram's ICMP error (ECONNREFUSED: the daemon's port was closed then)
// instead of sending this one. True if the whole datagram went out.
bool udp_send(int fd, const void* data, size_t len, int flags = 0);

// A nonce for matching replies to requests.
uint64_t random_nonce();

// What a reply handler makes of one datagram, besides a result (<= 0) that
// ends the exchange.
inline constexpr int kNotMine = 1;  // not the reply: keep listening
inline constexpr int kAskAgain = 2; // send the request again now, as a fresh try not counted
                                    // (a challenge answered: the request now carries its cookie)

// send() the request up to `tries` times, each followed by up to try_ms of
// listening on fd; every datagram that decodes goes to heard(), until it
// returns a result. FOVEA_ERR_TIMEOUT, with no message set, when no try was
// answered (the caller names what went unanswered); send()'s error as it is.
int udp_exchange(int fd, int tries, int try_ms, const std::function<int()>& send,
                 const std::function<int(const fovea_dgram_header&, const void* body, size_t len)>& heard);

} // namespace fovea::client
