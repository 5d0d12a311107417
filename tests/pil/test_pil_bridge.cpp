// test_pil_bridge.cpp - the PIL bridge (host_sim/pil PilBoards) against a board on a Unix
// socket that talks garbage between its frames: every malformed line and every BEL counted,
// none forwarded, the lockstep unaffected; and a silent board named with its socket.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <string>
#include <thread>

#include "pil_boards.hpp"

extern "C" {
#include "pil_node.h"
}

namespace {

int g_conn = -1;
std::atomic<int> g_injected{0};

// The board's writes, with two malformed lines and a BEL before every frame.
void noisy_write(const char* s, uint32_t n) {
  if (n > 0 && s[0] == 't') {
    static const char junk[] = "zz\rt8000\r\a";
    (void)!::send(g_conn, junk, sizeof junk - 1, MSG_NOSIGNAL);
    ++g_injected;
  }
  (void)!::send(g_conn, s, n, MSG_NOSIGNAL);
}

int listen_on(const std::string& path) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strncpy(a.sun_path, path.c_str(), sizeof a.sun_path - 1);
  ::unlink(path.c_str());
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) < 0 || ::listen(fd, 1) < 0)
    return -1;
  return fd;
}

std::string sock_path(const char* tag) {
  return "/tmp/wb-pil-bridge-" + std::to_string(::getpid()) + "-" + tag + ".sock";
}

}  // namespace

TEST(PilBridge, MalformedBoardOutputIsCountedNotForwarded) {
  const std::string path = sock_path("noisy");
  const int srv = listen_on(path);
  ASSERT_GE(srv, 0);
  static pil_node node;
  std::thread board([srv] {
    g_conn = ::accept(srv, nullptr, nullptr);
    pil_node_init(&node, 1, noisy_write);
    char buf[512];
    for (;;) {
      const ssize_t n = ::read(g_conn, buf, sizeof buf);
      if (n <= 0) break;
      bool closed = false;
      for (ssize_t i = 0; i < n && !closed; ++i) closed = pil_node_feed(&node, buf[i]) == PIL_CLOSED;
      if (closed) break;
    }
    ::close(g_conn);
  });
  uint64_t master_frames = 0;
  {
    wb::pil::PilBoards b({1}, {path}, 5.0, 5.0);
    wb_bus* master = b.open_robot_endpoint();
    for (uint32_t tick = 0; tick < 120; ++tick) {
      const auto cmds = b.exchange(tick, {wb::JointSensors{}});
      ASSERT_EQ(cmds.size(), 1u);
      if (tick > 0) {
        EXPECT_EQ(cmds[0].state, 1);  // DISABLED after the first tick
      }
      wb_can_frame f;
      while (wb_bus_recv(master, &f, 0) == 1) {
        EXPECT_NE(f.id, 0x800u);  // nothing malformed reaches the robot bus
        ++master_frames;
      }
    }
    const wb::pil::PilCounters& c = b.counters(0);
    // 120 actuator frames, a telemetry pair every 5 ticks, the heartbeat of tick 100
    EXPECT_EQ(c.from_board, 120u + 2u * 24u + 1u);
    EXPECT_EQ(master_frames, c.from_board - 120u);  // all but the actuator frames
    EXPECT_EQ(c.bad_lines, 2u * c.from_board);
    EXPECT_EQ(c.board_errors, c.from_board);
    EXPECT_EQ(c.to_board, 120u);
  }  // closes the channel: the board sees "C"
  board.join();
  ::close(srv);
  ::unlink(path.c_str());
  EXPECT_EQ(node.ticks, 120u);
  EXPECT_EQ(node.slcan.rejected, 0u);  // the bridge sent nothing malformed
  EXPECT_EQ(static_cast<uint64_t>(g_injected.load()), 120u + 2u * 24u + 1u);
}

TEST(PilBridge, SilentBoardIsNamedWithItsSocket) {
  const std::string path = sock_path("silent");
  const int srv = listen_on(path);
  ASSERT_GE(srv, 0);
  std::thread board([srv] {
    const int c = ::accept(srv, nullptr, nullptr);
    (void)!::write(c, "\r", 1);  // acknowledges "O", then never answers
    char buf[256];
    while (::read(c, buf, sizeof buf) > 0) {
    }
    ::close(c);
  });
  try {
    wb::pil::PilBoards b({3}, {path}, 0.3, 5.0);
    b.exchange(7, {wb::JointSensors{}});
    ADD_FAILURE() << "no BoardSilent";
  } catch (const wb::BoardSilent& e) {
    EXPECT_EQ(e.node(), 3);
    const std::string what = e.what();
    EXPECT_NE(what.find("board 3"), std::string::npos) << what;
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find("tick 7"), std::string::npos) << what;
  }
  board.join();
  ::close(srv);
  ::unlink(path.c_str());
}

TEST(PilBridge, RefusesWrongSocketCount) {
  EXPECT_THROW(wb::pil::PilBoards({1, 2}, {"/tmp/x"}), std::invalid_argument);
}
