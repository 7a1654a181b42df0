#include "ms/lcm_url.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <string_view>

namespace ms {

// ttl: 0 (datagrams never leave this host) unless MS_LCM_TTL (0..255) says otherwise, e.g.
// MS_LCM_TTL=1 for a run whose processes are on several hosts of one LAN (or in several
// network namespaces, tests/multihost).
static int urlTtl() {
  const char* env = std::getenv("MS_LCM_TTL");
  if (!env || !*env) return 0;
  char* end = nullptr;
  const long v = std::strtol(env, &end, 10);
  if (*end != '\0' || v < 0 || v > 255) {
    static bool warned = false;
    if (!warned) std::fprintf(stderr, "warning: MS_LCM_TTL=%s is not 0..255; using ttl=0\n", env);
    warned = true;
    return 0;
  }
  return static_cast<int>(v);
}

std::string udpmUrl(const std::string& group, int port) {
  std::ostringstream s;
  s << "udpm://" << group << ":" << port << "?ttl=" << urlTtl()
    << "&recv_buf_size=" << kRecvBufSize;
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

int isolatedBlockCount() {
  return (kIsolatedPortMax - kIsolatedPortMin) / kPortBlock;
}

namespace {

// True when `port` can be bound by a UDP socket without SO_REUSEADDR: no socket on this
// host (LCM's receive sockets set SO_REUSEADDR, ephemeral senders hold their port) uses it.
bool portFree(int port) {
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  a.sin_port = htons(static_cast<uint16_t>(port));
  const bool ok = bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0;
  close(fd);
  return ok;
}

bool ensureLockDir() {
  if (mkdir(kPortLockDir, 01777) == 0) {
    chmod(kPortLockDir, 01777);  // umask-proof: every user's runs share the directory
    return true;
  }
  struct stat st {};
  return errno == EEXIST && stat(kPortLockDir, &st) == 0 && S_ISDIR(st.st_mode);
}

}  // namespace

int allocatePortBlock(int first_block) {
  const int n = isolatedBlockCount();
  const bool locks = ensureLockDir();
  static bool warned = false;
  if (!locks && !warned) {
    warned = true;
    std::fprintf(stderr,
                 "warning: cannot use %s for isolated-port locks (%s); ports are only "
                 "bind-tested\n",
                 kPortLockDir, std::strerror(errno));
  }
  first_block = ((first_block % n) + n) % n;
  for (int i = 0; i < n; ++i) {
    const int b = (first_block + i) % n;
    const int base = kIsolatedPortMin + b * kPortBlock;
    int fd = -1;
    if (locks) {
      const std::string path = std::string(kPortLockDir) + "/" + std::to_string(base) + ".lock";
      // No O_CLOEXEC: children inherit the descriptor and with it the lock.
      fd = open(path.c_str(), O_RDWR | O_CREAT, 0666);
      if (fd < 0) continue;
      fchmod(fd, 0666);
      if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
        close(fd);
        continue;
      }
    }
    bool free = true;
    for (int p = base; p < base + kPortBlock && free; ++p) free = portFree(p);
    if (free) return base;  // fd stays open: the lock is held until the process exits
    if (fd >= 0) close(fd);
  }
  std::fprintf(stderr, "error: no free isolated LCM port block in %d..%d (%d blocks taken)\n",
               kIsolatedPortMin, kIsolatedPortMax - 1, n);
  return -1;
}

int isolatedPort() {
  static std::mutex mu;
  static int port = 0;
  std::lock_guard<std::mutex> lock(mu);
  if (port == 0) {
    // Spread the starting block by pid so concurrent runs rarely probe the same blocks.
    const unsigned h = static_cast<unsigned>(getpid()) * 2654435761u;
    port = allocatePortBlock(static_cast<int>(h % static_cast<unsigned>(isolatedBlockCount())));
  }
  return port;
}

std::string isolatedUrl() {
  const int p = isolatedPort();
  return p < 0 ? std::string() : udpmUrl(kDefaultGroup, p);
}

std::string newIsolatedUrl() {
  const int start = isolatedPort();
  if (start < 0) return std::string();
  const int p = allocatePortBlock((start - kIsolatedPortMin) / kPortBlock + 1);
  return p < 0 ? std::string() : udpmUrl(kDefaultGroup, p);
}

namespace {
// The lane and robot of a channel without building strings (every publish asks).
Lane laneOf(std::string_view ch) {
  const auto dot = ch.find('.');
  if (dot == std::string_view::npos || dot == 0) return Lane::World;
  const std::string_view topic = ch.substr(dot + 1);
  if (topic == "IMAGE" || topic == "DEPTH" || topic == "SCAN") return Lane::Heavy;
  return Lane::Robot;
}
int slotOf(std::string_view robot) {
  uint32_t h = 2166136261u;  // FNV-1a, 32 bit
  for (unsigned char c : robot) {
    h ^= c;
    h *= 16777619u;
  }
  return static_cast<int>(h % static_cast<uint32_t>(kRobotSlots));
}
}  // namespace

Lane channelLane(const std::string& ch) {
  return laneOf(ch);
}

std::string channelRobot(const std::string& ch) {
  const auto dot = ch.find('.');
  if (dot == std::string::npos || dot == 0) return std::string();
  return ch.substr(0, dot);
}

int robotSlot(const std::string& robot) {
  return slotOf(robot);
}

int laneOffset(Lane lane, const std::string& robot) {
  if (lane == Lane::World || robot.empty()) return 0;
  return 1 + 2 * robotSlot(robot) + (lane == Lane::Heavy ? 1 : 0);
}

int channelOffset(const std::string& ch) {
  const Lane lane = laneOf(ch);
  if (lane == Lane::World) return 0;
  const std::string_view robot = std::string_view(ch).substr(0, ch.find('.'));
  return 1 + 2 * slotOf(robot) + (lane == Lane::Heavy ? 1 : 0);
}

int udpmPort(const std::string& url) {
  if (url.rfind("udpm://", 0) != 0) return -1;
  const std::size_t q = url.find('?', 7);
  const std::string addr = url.substr(7, q == std::string::npos ? std::string::npos : q - 7);
  const auto colon = addr.rfind(':');
  return colon == std::string::npos ? kDefaultPort : std::atoi(addr.c_str() + colon + 1);
}

bool placementEnabled(const std::string& base) {
  if (base.rfind("udpm://", 0) != 0) return false;
  const char* env = std::getenv("MS_LCM_PLACEMENT");
  return !(env && std::string(env) == "flat");
}

std::string urlAtOffset(const std::string& base_url, int offset) {
  const std::string base = withRecvBuf(base_url);
  if (base.rfind("udpm://", 0) != 0 || offset == 0) return base;
  const std::size_t start = 7;
  const std::size_t q = base.find('?', start);
  const std::string addr =
      base.substr(start, q == std::string::npos ? std::string::npos : q - start);
  const std::string opts = q == std::string::npos ? std::string() : base.substr(q);
  std::string group = addr;
  int port = kDefaultPort;
  const auto colon = addr.rfind(':');
  if (colon != std::string::npos) {
    group = addr.substr(0, colon);
    port = std::atoi(addr.c_str() + colon + 1);
  }
  if (group.empty()) group = kDefaultGroup;
  return "udpm://" + group + ":" + std::to_string(port + offset) + opts;
}

std::string channelUrl(const std::string& base, const std::string& ch) {
  return urlAtOffset(base, placementEnabled(base) ? channelOffset(ch) : 0);
}

std::string robotUrl(const std::string& base, const std::string& robot, bool heavy) {
  return urlAtOffset(
      base, placementEnabled(base) ? laneOffset(heavy ? Lane::Heavy : Lane::Robot, robot) : 0);
}

std::vector<int> allOffsets(const std::string& base) {
  // The world port last: a recorder that subscribes a pattern in this order (ms::Bus does)
  // is listening on every port once it has recorded anything from the world port, which is
  // what ms-scenario's start-up probe checks.
  std::vector<int> v;
  if (placementEnabled(base))
    for (int k = 1; k <= 2 * kRobotSlots; ++k) v.push_back(k);
  v.push_back(0);
  return v;
}

std::vector<int> robotOffsets(const std::vector<std::string>& robots) {
  std::vector<int> v;
  auto add = [&v](int off) {
    for (int o : v)
      if (o == off) return;
    v.push_back(off);
  };
  for (const auto& r : robots) {
    add(laneOffset(Lane::Robot, r));
    add(laneOffset(Lane::Heavy, r));
  }
  v.push_back(0);
  return v;
}

bool isChannelPattern(const std::string& ch) {
  return ch.find_first_of("*+?[](){}|\\^$") != std::string::npos;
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
