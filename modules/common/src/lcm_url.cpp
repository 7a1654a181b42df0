#include "ms/lcm_url.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>

namespace ms {

std::string udpmUrl(const std::string& group, int port) {
  std::ostringstream s;
  s << "udpm://" << group << ":" << port << "?ttl=0&recv_buf_size=" << kRecvBufSize;
  return s.str();
}

std::string withRecvBuf(const std::string& url) {
  if (url.rfind("udpm://", 0) != 0) return url;
  if (url.find("recv_buf_size=") != std::string::npos) return url;
  const char sep = url.find('?') == std::string::npos ? '?' : '&';
  return url + sep + "recv_buf_size=" + std::to_string(kRecvBufSize);
}

std::string defaultUrl() {
  const char* env = std::getenv("LCM_DEFAULT_URL");
  if (env && *env) return withRecvBuf(env);
  return udpmUrl(kDefaultGroup, kDefaultPort);
}

int isolatedPort() {
  // Ports 10000..31999 keyed by pid: processes alive at the same time have distinct pids,
  // so concurrently running tests (ctest -j) practically never share a port. The range
  // stays below Linux's ephemeral ports (32768..60999): an ephemeral UDP socket bound
  // without SO_REUSEADDR on our port would make LCM's bind fail.
  return 10000 + static_cast<int>(getpid() % 22000);
}

std::string isolatedUrl() {
  return udpmUrl(kDefaultGroup, isolatedPort());
}

namespace {

long readLong(const char* path) {
  std::ifstream f(path);
  long v = -1;
  if (f) f >> v;
  return v;
}

// True when the routing table has a route that covers 224.0.0.0/4 (a default route
// or an explicit multicast route), as udpm needs to send.
bool haveMulticastRoute() {
  std::ifstream f("/proc/net/route");
  if (!f) return true;  // cannot tell: do not warn
  std::string line;
  std::getline(f, line);  // header
  while (std::getline(f, line)) {
    std::istringstream s(line);
    std::string iface, dest_hex, gw, flags, refcnt, use, metric, mask_hex;
    s >> iface >> dest_hex >> gw >> flags >> refcnt >> use >> metric >> mask_hex;
    const unsigned long dest = std::strtoul(dest_hex.c_str(), nullptr, 16);
    const unsigned long mask = std::strtoul(mask_hex.c_str(), nullptr, 16);
    // /proc/net/route is little-endian on x86: 224.0.0.0 reads as 0x000000E0.
    const unsigned long mc = 0x000000E0UL;
    if ((mc & mask) == (dest & mask)) return true;
  }
  return false;
}

}  // namespace

bool checkTransport(const std::string& url, const std::string& program) {
  static std::mutex mu;
  static std::set<std::string> warned;
  std::lock_guard<std::mutex> lock(mu);
  if (url.rfind("udpm://", 0) != 0) return true;
  bool ok = true;
  auto once = [&](const std::string& key, const std::string& msg) {
    if (warned.insert(key).second) std::fprintf(stderr, "%s: %s\n", program.c_str(), msg.c_str());
    ok = false;
  };
  const long rmem = readLong("/proc/sys/net/core/rmem_max");
  std::size_t want = kRecvBufSize;
  const auto pos = url.find("recv_buf_size=");
  if (pos != std::string::npos) want = std::strtoul(url.c_str() + pos + 14, nullptr, 10);
  if (rmem >= 0 && static_cast<std::size_t>(rmem) < want)
    once("rmem", "warning: kernel caps the UDP receive buffer at " + std::to_string(rmem) +
                     " B < " + std::to_string(want) +
                     " B needed; large messages (images) will be lost. Fix: sysctl -w "
                     "net.core.rmem_max=" +
                     std::to_string(want));
  if (!haveMulticastRoute())
    once("route",
         "error: no route for UDP multicast (224.0.0.0/4); LCM udpm cannot send. Fix: ip route "
         "add 224.0.0.0/4 dev lo");
  return ok;
}

}  // namespace ms
