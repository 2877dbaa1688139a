// ValidateLcmUrl: udpm:// is allowed only when the multicast group routes via lo (or the caller
// opts into the network with ttl > 0). The routing table is given as /proc/net/route text,
// built here the way the kernel prints it (network-order address as a native integer).

#include <arpa/inet.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "drivers/lcm/lcm_publisher.h"

namespace brake_hil::drivers::lcm {
namespace {

constexpr char kHeader[] =
    "Iface\tDestination\tGateway \tFlags\tRefCnt\tUse\tMetric\tMask\t\tMTU\tWindow\tIRTT   "
    "                                                    \n";

std::uint32_t Ip(int a, int b, int c, int d) {
  return (static_cast<std::uint32_t>(a) << 24) | (static_cast<std::uint32_t>(b) << 16) |
         (static_cast<std::uint32_t>(c) << 8) | static_cast<std::uint32_t>(d);
}

std::uint32_t Mask(int prefix) { return prefix == 0 ? 0u : ~0u << (32 - prefix); }

// One /proc/net/route line; addresses in host order.
std::string Route(const char* iface, std::uint32_t destination, int prefix, int flags = 0x0001,
                  int metric = 0) {
  char line[256];
  std::snprintf(line, sizeof line, "%s\t%08X\t%08X\t%04X\t0\t0\t%d\t%08X\t0\t0\t0\n", iface,
                htonl(destination), htonl(flags & 0x2 ? Ip(192, 0, 2, 1) : 0u), flags, metric,
                htonl(Mask(prefix)));
  return line;
}

// This machine's main namespace: default via eth0, the local /24 on eth0.
const std::string kHostTable =
    std::string(kHeader) + Route("eth0", 0, 0, 0x0003) + Route("eth0", Ip(192, 0, 2, 0), 24);
// The same plus the loopback multicast route of tools/vcan-sandbox.
const std::string kLoopbackTable = kHostTable + Route("lo", Ip(224, 0, 0, 0), 4);

TEST(RouteInterfaceTest, LongestPrefixWins) {
  std::string error;
  EXPECT_EQ(RouteInterface(kHostTable, Ip(239, 255, 76, 67), &error), "eth0");
  EXPECT_EQ(RouteInterface(kLoopbackTable, Ip(239, 255, 76, 67), &error), "lo");
  EXPECT_EQ(RouteInterface(kLoopbackTable, Ip(192, 0, 2, 7), &error), "eth0");
  // A more specific route for the LCM group beats the /4.
  const std::string specific = kLoopbackTable + Route("wlan0", Ip(239, 255, 0, 0), 16);
  EXPECT_EQ(RouteInterface(specific, Ip(239, 255, 76, 67), &error), "wlan0");
  EXPECT_EQ(RouteInterface(specific, Ip(239, 1, 2, 3), &error), "lo");
  EXPECT_TRUE(error.empty()) << error;
}

TEST(RouteInterfaceTest, DownRoutesAreIgnoredAndMetricBreaksTies) {
  std::string error;
  const std::string down = kHostTable + Route("lo", Ip(224, 0, 0, 0), 4, /*flags=*/0x0000);
  EXPECT_EQ(RouteInterface(down, Ip(239, 255, 76, 67), &error), "eth0");
  const std::string tie = std::string(kHeader) + Route("eth1", Ip(224, 0, 0, 0), 4, 1, 100) +
                          Route("lo", Ip(224, 0, 0, 0), 4, 1, 10);
  EXPECT_EQ(RouteInterface(tie, Ip(239, 255, 76, 67), &error), "lo");
}

TEST(RouteInterfaceTest, NoMatchAndMalformedText) {
  std::string error;
  EXPECT_EQ(RouteInterface(std::string(kHeader), Ip(239, 255, 76, 67), &error), std::nullopt);
  EXPECT_TRUE(error.empty());
  EXPECT_EQ(RouteInterface(std::string(kHeader) + "eth0\tZZZZ\n", Ip(1, 2, 3, 4), &error),
            std::nullopt);
  EXPECT_NE(error.find("line 2"), std::string::npos) << error;
  error.clear();
  EXPECT_EQ(RouteInterface("not a route table\n", Ip(1, 2, 3, 4), &error), std::nullopt);
  EXPECT_NE(error.find("header"), std::string::npos) << error;
}

TEST(RouteInterfaceTest, ParsesThisMachinesTable) {
  // Whatever the table holds, the kernel's own text must parse.
  std::FILE* f = std::fopen("/proc/net/route", "r");
  if (f == nullptr) GTEST_SKIP() << "no /proc/net/route";
  std::string text;
  char buffer[4096];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) text.append(buffer, n);
  std::fclose(f);
  std::string error;
  RouteInterface(text, Ip(239, 255, 76, 67), &error);
  EXPECT_TRUE(error.empty()) << error;
}

TEST(ValidateLcmUrlTest, UdpmRefusedWhenTheGroupRoutesOffHost) {
  std::string error;
  EXPECT_FALSE(
      ValidateLcmUrlWithRoutes("udpm://239.255.76.67:7667?ttl=0", false, kHostTable, &error));
  EXPECT_NE(error.find("udpm://239.255.76.67:7667?ttl=0"), std::string::npos) << error;
  EXPECT_NE(error.find("'eth0'"), std::string::npos) << error;
  EXPECT_NE(error.find("ip route add 224.0.0.0/4 dev lo"), std::string::npos) << error;
  EXPECT_NE(error.find("tools/vcan-sandbox"), std::string::npos) << error;
  // ttl missing means ttl=0: same verdict.
  EXPECT_FALSE(ValidateLcmUrlWithRoutes("udpm://239.255.76.67:7667", false, kHostTable, &error));
  // No route at all.
  EXPECT_FALSE(ValidateLcmUrlWithRoutes("udpm://239.255.76.67:7667", false, kHeader, &error));
  EXPECT_NE(error.find("no route to 239.255.76.67"), std::string::npos) << error;
}

TEST(ValidateLcmUrlTest, UdpmAcceptedViaLoopback) {
  std::string error;
  EXPECT_TRUE(
      ValidateLcmUrlWithRoutes("udpm://239.255.76.67:7667?ttl=0", false, kLoopbackTable, &error))
      << error;
  EXPECT_TRUE(ValidateLcmUrlWithRoutes("udpm://", false, kLoopbackTable, &error)) << error;
  EXPECT_TRUE(ValidateLcmUrlWithRoutes("udpm://239.1.2.3:9000?recv_buf_size=200000&ttl=0", false,
                                       kLoopbackTable, &error))
      << error;
}

TEST(ValidateLcmUrlTest, NetworkNeedsBothTtlAndOptIn) {
  std::string error;
  EXPECT_TRUE(ValidateLcmUrlWithRoutes("udpm://239.255.76.67:7667?ttl=1", true, kHostTable, &error))
      << error;
  EXPECT_FALSE(
      ValidateLcmUrlWithRoutes("udpm://239.255.76.67:7667?ttl=1", false, kHostTable, &error));
  EXPECT_FALSE(
      ValidateLcmUrlWithRoutes("udpm://239.255.76.67:7667?ttl=0", true, kHostTable, &error));
  EXPECT_NE(error.find("ttl=0"), std::string::npos) << error;
}

TEST(ValidateLcmUrlTest, MalformedUdpmUrls) {
  std::string error;
  EXPECT_FALSE(
      ValidateLcmUrlWithRoutes("udpm://239.255.76.67:7667?ttl=abc", true, kLoopbackTable, &error));
  EXPECT_NE(error.find("ttl"), std::string::npos) << error;
  EXPECT_FALSE(ValidateLcmUrlWithRoutes("udpm://10.0.0.1:7667", false, kLoopbackTable, &error));
  EXPECT_NE(error.find("not an IPv4 multicast group"), std::string::npos) << error;
  EXPECT_FALSE(ValidateLcmUrlWithRoutes("239.255.76.67:7667", false, kLoopbackTable, &error));
  EXPECT_NE(error.find("PROVIDER://"), std::string::npos) << error;
}

TEST(ValidateLcmUrlTest, OtherProvidersPassWithoutRoutes) {
  std::string error;
  for (const char* url : {"memq://", "file:///tmp/run.lcmlog?mode=w", "tcpq://127.0.0.1:7700"}) {
    EXPECT_TRUE(ValidateLcmUrlWithRoutes(url, false, "garbage", &error)) << url << ": " << error;
    EXPECT_TRUE(ValidateLcmUrl(url, false, &error)) << url << ": " << error;
  }
}

TEST(ValidateLcmUrlTest, EmptyUrlMeansLcmDefaultUrlOrUdpmDefault) {
  std::string error;
  const char* saved = std::getenv("LCM_DEFAULT_URL");
  const std::string saved_value = saved ? saved : "";
  ::unsetenv("LCM_DEFAULT_URL");
  EXPECT_FALSE(ValidateLcmUrlWithRoutes("", false, kHostTable, &error));
  EXPECT_NE(error.find("udpm://239.255.76.67:7667?ttl=0"), std::string::npos) << error;
  ::setenv("LCM_DEFAULT_URL", "memq://", 1);
  EXPECT_TRUE(ValidateLcmUrlWithRoutes("", false, kHostTable, &error)) << error;
  if (saved) {
    ::setenv("LCM_DEFAULT_URL", saved_value.c_str(), 1);
  } else {
    ::unsetenv("LCM_DEFAULT_URL");
  }
}

}  // namespace
}  // namespace brake_hil::drivers::lcm
