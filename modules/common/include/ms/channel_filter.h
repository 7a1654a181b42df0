// The kernel channel filter of ms::Bus (bus.h): a classic BPF socket filter for a UDP
// socket that receives LCM udpm datagrams.
//
// LCM's wire format: a short message (one datagram) is magic "LC02", a 32-bit sequence
// number, the channel name NUL-terminated, the payload; a large message is fragments with
// magic "LC03" (the channel only in fragment 0). A socket filter of a UDP socket sees the
// datagram from the UDP header (8 bytes) on. The program passes every datagram that is not a
// short message (fragments, and whatever else LCM itself then drops or takes) and a short
// message only when its channel is one of `channels`, compared as LCM matches a plain
// subscription ("^name$" as a regular expression: a '.' matches any one character).
#pragma once

#include <linux/filter.h>

#include <string>
#include <vector>

namespace ms {

constexpr int kUdpHeaderSize = 8;
constexpr int kLcmShortHeaderSize = 8;            // magic + sequence number
constexpr unsigned kLcmMagicShort = 0x4c433032u;  // "LC02"

/// The program for `channels` (plain names only; empty: no short message passes). Empty
/// result when it cannot be expressed (a name longer than LCM's 63 characters, or too many
/// names for one program): the caller then filters nothing.
std::vector<sock_filter> lcmChannelFilter(const std::vector<std::string>& channels);
/// Attaches lcmChannelFilter(channels) to socket `fd` (replacing a previous one). False, and
/// no filter attached, when the program cannot be built or the kernel refuses it.
bool attachChannelFilter(int fd, const std::vector<std::string>& channels);
/// Removes the filter (the socket receives everything again).
void detachChannelFilter(int fd);

}  // namespace ms
