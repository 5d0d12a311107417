#include "pil_boards.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <sstream>
#include <thread>

#include "can_codec.hpp"

namespace wb::pil {
namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// seconds as a person writes them (20, 0.5), not std::to_string's 20.000000
std::string secs(double s) {
  std::ostringstream o;
  o << s;
  return o.str();
}

std::string where(int node, const std::string& path) {
  return "board " + std::to_string(node) + " (PIL socket " + path + ")";
}

}  // namespace

PilBoards::PilBoards(std::vector<int> nodes, std::vector<std::string> sockets,
                     double tick_timeout_s, double connect_s)
    : PlantLink(nodes.size()),
      nodes_(std::move(nodes)),
      robot_(std::make_unique<wb_inproc_bus>()),
      tick_timeout_s_(tick_timeout_s) {
  if (sockets.size() != nodes_.size())
    throw std::invalid_argument("PIL: " + std::to_string(nodes_.size()) +
                                " boards need as many sockets, got " +
                                std::to_string(sockets.size()));
  wb_inproc_init(robot_.get());
  links_.resize(nodes_.size());
  for (size_t i = 0; i < nodes_.size(); ++i) {
    Link& l = links_[i];
    l.node = nodes_[i];
    l.path = sockets[i];
    wb_slcan_init(&l.rx, 1);  // the bridge checks frames; the channel state is the board's
    l.ep = wb_inproc_open(robot_.get(), 0);
    if (!l.ep) throw std::runtime_error("PIL: out of in-process endpoints");
    wb_board_config cfg;
    wb_board_default_config(&cfg, static_cast<uint8_t>(l.node));
    uint32_t ids[4];
    const unsigned k = wb_board_rx_ids(&cfg, ids, 4);
    for (unsigned j = 0; j < k; ++j) wb_inproc_add_filter(l.ep, ids[j], 0x7FF);
  }
  try {
    for (Link& l : links_) connect_link(l, connect_s);
  } catch (...) {
    for (Link& l : links_)
      if (l.fd >= 0) ::close(l.fd);
    throw;
  }
}

PilBoards::~PilBoards() {
  // "C" ends the board's run: it prints its counters on its console and QEMU exits. Wait for
  // the acknowledge before closing: QEMU drops what is still unread in the socket when the
  // client hangs up, and the UART takes one byte at a time.
  for (Link& l : links_)
    if (l.fd >= 0) (void)!::send(l.fd, "C\r", 2, MSG_NOSIGNAL);
  for (Link& l : links_) {
    if (l.fd < 0) continue;
    try {
      read_ack(l, 2.0);  // QEMU answers in milliseconds; a hung board costs 2 s
    } catch (const std::exception&) {
      // the board is gone or silent: nothing left to close but the socket
    }
    ::close(l.fd);
  }
}

void PilBoards::connect_link(Link& l, double connect_s) {
  const double deadline = now_s() + connect_s;
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (l.path.size() >= sizeof addr.sun_path)
    throw std::runtime_error(where(l.node, l.path) + ": path longer than " +
                             std::to_string(sizeof addr.sun_path - 1) + " bytes");
  std::memcpy(addr.sun_path, l.path.c_str(), l.path.size() + 1);
  std::string last_error;
  for (;;) {
    l.fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (l.fd < 0) throw std::runtime_error(std::string("PIL: socket: ") + std::strerror(errno));
    if (::connect(l.fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0) break;
    last_error = std::strerror(errno);
    ::close(l.fd);
    l.fd = -1;
    if (now_s() > deadline)
      throw BoardSilent(l.node, where(l.node, l.path) + ": cannot connect within " +
                                    secs(connect_s) + " s: " + last_error);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // A bit rate, then open: a byte written before the board's UART is enabled may be lost, so
  // "O" is repeated until the board answers (the acknowledges of repeats are skipped later).
  write_all(l, "S8\r", 3);
  for (;;) {
    write_all(l, "O\r", 2);
    try {
      read_ack(l, 0.5);
      return;
    } catch (const BoardSilent&) {
      if (now_s() > deadline) throw;
    }
  }
}

void PilBoards::write_all(Link& l, const char* s, size_t n) {
  while (n > 0) {
    // MSG_NOSIGNAL: a board that died is an error to name, not a SIGPIPE
    const ssize_t w = ::send(l.fd, s, n, MSG_NOSIGNAL);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0)
      throw std::runtime_error(where(l.node, l.path) + ": write: " + std::strerror(errno));
    s += w;
    n -= static_cast<size_t>(w);
  }
}

// One byte at a time from l.inbuf, refilled from the socket: the same parser the board runs.
// kind: 1 frame in *f, 2 a bare '\r' (an acknowledge).
static int next_event(wb_slcan_rx* rx, std::string* inbuf, size_t* pos, wb_can_frame* f,
                      PilCounters* c) {
  while (*pos < inbuf->size()) {
    const char ch = (*inbuf)[(*pos)++];
    if (ch == '\a') {
      ++c->board_errors;
      continue;
    }
    if (ch == '\r' && rx->len == 0 && !rx->discarding) return 2;
    const wb_slcan_event e = wb_slcan_feed(rx, ch, f);
    if (e == WB_SLCAN_FRAME) return 1;
    if (e != WB_SLCAN_NONE) ++c->bad_lines;  // a board sends frames only
  }
  return 0;
}

static bool fill(int fd, std::string* inbuf, size_t* pos, double timeout_s, int node,
                 const std::string& path) {
  inbuf->erase(0, *pos);
  *pos = 0;
  pollfd p{fd, POLLIN, 0};
  const int r = ::poll(&p, 1, static_cast<int>(timeout_s * 1000) + 1);
  if (r < 0 && errno != EINTR)
    throw std::runtime_error(where(node, path) + ": poll: " + std::strerror(errno));
  if (r <= 0) return false;
  char buf[4096];
  const ssize_t n = ::read(fd, buf, sizeof buf);
  if (n == 0)
    throw BoardSilent(node, where(node, path) + ": the board closed the connection (QEMU "
                                                "exited?)");
  if (n < 0 && errno != EINTR && errno != EAGAIN)
    throw std::runtime_error(where(node, path) + ": read: " + std::strerror(errno));
  if (n > 0) inbuf->append(buf, static_cast<size_t>(n));
  return true;
}

void PilBoards::read_ack(Link& l, double timeout_s) {
  const double deadline = now_s() + timeout_s;
  size_t pos = 0;
  for (;;) {
    wb_can_frame f;
    const int k = next_event(&l.rx, &l.inbuf, &pos, &f, &l.counters);
    if (k == 2) {
      l.inbuf.erase(0, pos);
      return;
    }
    if (k == 1) ++l.counters.bad_lines;  // no frame before the channel is open
    if (k == 0) {
      const double left = deadline - now_s();
      if (left <= 0 || !fill(l.fd, &l.inbuf, &pos, left, l.node, l.path))
        throw BoardSilent(l.node, where(l.node, l.path) + ": no acknowledge within " +
                                      secs(timeout_s) + " s");
    }
  }
}

bool PilBoards::read_frame(Link& l, wb_can_frame* f, double timeout_s, uint32_t tick) {
  const double deadline = now_s() + timeout_s;
  size_t pos = 0;
  for (;;) {
    const int k = next_event(&l.rx, &l.inbuf, &pos, f, &l.counters);
    if (k == 1) {
      l.inbuf.erase(0, pos);
      ++l.counters.from_board;
      return true;
    }
    if (k == 2) continue;  // the acknowledge of a repeated "O"
    const double left = deadline - now_s();
    if (left <= 0 || !fill(l.fd, &l.inbuf, &pos, left, l.node, l.path))
      throw BoardSilent(l.node, where(l.node, l.path) + " silent: no actuator frame for tick " +
                                    std::to_string(tick) + " within " +
                                    secs(tick_timeout_s_) + " s");
  }
}

std::vector<JointCommand> PilBoards::exchange(uint32_t tick, const std::vector<JointSensors>& s) {
  if (s.size() != nodes_.size()) throw std::invalid_argument("PIL: one sensor set per node");
  const wb_frame_type& sensor = frame_type("SENSOR");
  const wb_frame_type& actuator = frame_type("ACTUATOR");
  // down: per board its robot frames since the last tick, then its SENSOR frame, in one write
  std::string out;
  for (size_t i = 0; i < links_.size(); ++i) {
    Link& l = links_[i];
    out.clear();
    char line[WB_SLCAN_FRAME_CHARS];
    wb_can_frame f;
    while (wb_bus_recv(l.ep, &f, 0) == 1) {
      const size_t n = wb_slcan_encode(&f, line, sizeof line);
      if (n == 0) continue;  // not a standard data frame: no CAN controller would carry it
      out.append(line, n);
      ++l.counters.to_board;
    }
    int32_t raw[WB_SENSOR_NSIG] = {s[i].motor_counts, s[i].link_counts,
                                   static_cast<int32_t>(tick & 255u)};
    wb_encode(sensor.desc, sensor.id_base + static_cast<uint32_t>(l.node), raw, &f);
    out.append(line, wb_slcan_encode(&f, line, sizeof line));
    ++l.counters.to_board;
    write_all(l, out.data(), out.size());
  }
  // up: in node order, the board's robot frames onto the bus until its ACTUATOR frame
  std::vector<JointCommand> cmds(nodes_.size());
  for (size_t i = 0; i < links_.size(); ++i) {
    Link& l = links_[i];
    for (;;) {
      wb_can_frame f;
      read_frame(l, &f, tick_timeout_s_, tick);
      unsigned idx = 0;
      if (frame_type_of(f.id, &idx) != &actuator) {
        wb_bus_send(l.ep, &f);
        continue;
      }
      if (static_cast<int>(idx) != l.node) {
        ++l.counters.bad_lines;  // another node's actuator frame on this socket
        continue;
      }
      Decoded d = decode(actuator, f);
      if (d.status != WB_OK || d.raw[WB_ACTUATOR_AC_TICK] != static_cast<int32_t>(tick & 255u)) {
        ++l.counters.bad_lines;  // a stale or damaged answer is not the answer to this tick
        continue;
      }
      cmds[i].tau_m = d.value[WB_ACTUATOR_AC_TAU_M];
      cmds[i].state = d.raw[WB_ACTUATOR_AC_STATE];
      break;
    }
  }
  return cmds;
}

wb_bus* PilBoards::open_robot_endpoint(bool recv_own) {
  wb_bus* e = wb_inproc_open(robot_.get(), recv_own ? 1 : 0);
  if (!e) throw std::runtime_error("PIL: out of in-process endpoints");
  return e;
}

std::string PilBoards::report() const {
  std::ostringstream o;
  for (const Link& l : links_) {
    o << "node " << l.node << ": to_board " << l.counters.to_board << " from_board "
      << l.counters.from_board << " bad_lines " << l.counters.bad_lines << " board_errors "
      << l.counters.board_errors << " (slcan rejected_by:";
    for (unsigned k = 1; k < WB_SLCAN_BAD_CLASSES; ++k) o << ' ' << l.rx.rejected_by[k];
    o << ")\n";
  }
  return o.str();
}

}  // namespace wb::pil
