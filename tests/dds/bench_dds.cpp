// bench_dds: the DDS floor under rimp. Round-trip latency (p50, p99) and throughput of a
// ping-pong over the loopback profile (deploy/dds/loopback.xml: UDPv4 on 127.0.0.1, no shared
// memory) for a RobotState and a 360-ray LaserScan, through rimp's Node (typed writer, wait-set
// executor on the spin() thread) and through bare Fast DDS (a plain DomainParticipant with the
// generated types and a listener that answers on Fast DDS's receive thread), in the same run,
// with the same participant profile and the same QoS (the lockstep "state" kind: reliable,
// keep-last 8). A second pass repeats it with Fast DDS's shared-memory transport, the intra-host
// alternative the loopback default does not use.
//
// Two processes, not two participants in one process: rimp's processes are separate, and Fast
// DDS delivers between participants of one process intra-process (no transport, no socket, no
// thread hand-off), which would measure a path the system never takes. The pong side is this
// same binary started again (--ping, --pong: fork + exec, fresh processes for every row).
//
// Latency: one sample in flight; throughput: a window of 8 in flight (the history depth, so
// nothing is overwritten), round trips per second. Targets: none fixed; the figure to compare is
// rimp against bare (the wrapper's overhead) and both against the whole system's time per step.
//   bench_dds [--rounds N] [--domain D]
#include "rimp/dds/node.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include <spdlog/spdlog.h>

#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#ifndef RIMP_SOURCE_DIR
#define RIMP_SOURCE_DIR "."
#endif

namespace rd = rimp::dds;
namespace msg = rimp::msg;
namespace fdds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

namespace {

constexpr auto kOk = eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
constexpr std::uint64_t kStop = ~0ull;  // step value that tells the pong side to leave
constexpr int kWindow = 8;              // = the lockstep history depth

void fill(msg::RobotState& m, std::uint64_t step) {
  m.step(step);
  m.pose().x(1.0);
  m.pose().y(2.0);
  m.pose().psi(0.5);
  m.v(0.3);
  m.omega(0.1);
}

void fill(msg::LaserScan& m, std::uint64_t step) {
  m.step(step);
  m.angle_min(-3.14159f);
  m.angle_increment(2.0f * 3.14159f / 360.0f);
  m.range_max(5.0f);
  m.ranges().assign(360, 4.25f);
}

template <class T>
std::size_t serializedSize(T& m) {
  typename rd::MessageTraits<T>::PubSubType type;
  return type.getSerializedSizeProvider(&m)();
}

// ---- transports ------------------------------------------------------------------------------

struct Transport {
  std::string label;    // loopback | shm
  std::string profile;  // <profile>.xml in dir
  std::string dir;
};

// The shared-memory variant: deploy/dds/qos.xml as is, and a participant profile that adds
// Fast DDS's SHM transport in front of the loopback UDP one (discovery stays on UDP).
Transport shmTransport(const std::string& source_dir) {
  const std::string dir = "/tmp/rimp-bench-dds-" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(source_dir + "/qos.xml", dir + "/qos.xml",
                             std::filesystem::copy_options::overwrite_existing);
  std::ifstream in(source_dir + "/loopback.xml");
  std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string shm_descriptor =
      "<transport_descriptor><transport_id>rimp_shm</transport_id><type>SHM</type></transport_descriptor>\n"
      "      <transport_descriptor>";
  xml.replace(xml.find("<transport_descriptor>"), std::string("<transport_descriptor>").size(), shm_descriptor);
  const std::string udp_use = "<userTransports><transport_id>rimp_udp_loopback</transport_id>";
  xml.replace(xml.find(udp_use), udp_use.size(),
              "<userTransports><transport_id>rimp_shm</transport_id><transport_id>rimp_udp_loopback</transport_id>");
  std::ofstream(dir + "/shm.xml") << xml;
  return {"shm", "shm", dir};
}

rd::DdsSettings settingsFor(int domain, const Transport& transport) {
  rd::DdsSettings s;
  s.domain_id = domain;
  s.profile = transport.profile;
  s.profile_dir = transport.dir;
  s.lockstep = true;
  return s;
}

// ---- the echo side (--pong) -------------------------------------------------------------------

double cpuSeconds();

// The pong side's CPU per echoed message, from its first sample to the stop marker (start-up
// excluded), handed back through a file.
struct PongCpu {
  std::string path;
  double start{-1.0};
  long messages{0};
  void count() {
    if (start < 0.0) start = cpuSeconds();
    ++messages;
  }
  void write() const {
    std::ofstream(path) << (messages > 1 ? 1e3 * (cpuSeconds() - start) / static_cast<double>(messages - 1) : -1.0);
  }
};

template <class T>
int pongRimp(int domain, const Transport& transport, PongCpu& cpu) {
  rd::Node node("bench-pong", settingsFor(domain, transport));
  const rd::Topic<T> ping{"rt/bench/ping", rd::QosKind::State};
  const rd::Topic<T> pong{"rt/bench/pong", rd::QosKind::State};
  auto writer = node.createWriter(pong);
  T echo;
  node.subscribe(ping, std::function<void(const T&)>([&](const T& m) {
                   if (m.step() == kStop) {
                     cpu.write();
                     node.requestStop();
                     return;
                   }
                   cpu.count();
                   echo = m;
                   writer->publish(echo);
                 }));
  node.spin();
  return 0;
}

fdds::DomainParticipant* bareParticipant(int domain, const Transport& transport) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  factory->load_profiles();
  factory->load_XML_profiles_file(transport.dir + "/qos.xml");
  factory->load_XML_profiles_file(transport.dir + "/" + transport.profile + ".xml");
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile("rimp_participant", qos) != kOk) {
    throw std::runtime_error("no rimp_participant profile in " + transport.dir);
  }
  auto* participant = factory->create_participant(domain, qos);
  if (participant == nullptr) throw std::runtime_error("cannot create a participant");
  return participant;
}

// Plain Fast DDS: participant, topics, writer and reader with the same XML QoS profiles.
template <class T>
struct Bare {
  using PubSub = typename rd::MessageTraits<T>::PubSubType;
  fdds::DomainParticipant* participant{nullptr};
  fdds::Publisher* publisher{nullptr};
  fdds::Subscriber* subscriber{nullptr};
  fdds::DataWriter* writer{nullptr};
  fdds::DataReader* reader{nullptr};

  Bare(int domain, const Transport& transport, const char* out_topic, const char* in_topic,
       fdds::DataReaderListener* listener) {
    participant = bareParticipant(domain, transport);
    fdds::TypeSupport type(new PubSub());
    type->auto_fill_type_object(false);
    type->auto_fill_type_information(false);
    type.register_type(participant);
    publisher = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    subscriber = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    fdds::Topic* out = participant->create_topic(out_topic, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::Topic* in = participant->create_topic(in_topic, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::DataWriterQos wqos;
    fdds::DataReaderQos rqos;
    publisher->get_datawriter_qos_from_profile("rimp_state_lockstep_writer", wqos);
    subscriber->get_datareader_qos_from_profile("rimp_state_lockstep_reader", rqos);
    writer = publisher->create_datawriter(out, wqos);
    reader = subscriber->create_datareader(in, rqos, listener);
    if (writer == nullptr || reader == nullptr) throw std::runtime_error("cannot create bare endpoints");
  }
  ~Bare() {
    participant->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  }
};

template <class T>
struct EchoListener : fdds::DataReaderListener {
  fdds::DataWriter* writer{nullptr};
  PongCpu* cpu{nullptr};
  std::mutex mutex;
  std::condition_variable cv;
  bool stop{false};
  void on_data_available(fdds::DataReader* reader) override {
    T m;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&m, &info) == kOk) {
      if (!info.valid_data) continue;
      if (m.step() == kStop) {
        cpu->write();
        std::lock_guard<std::mutex> lock(mutex);
        stop = true;
        cv.notify_all();
        return;
      }
      cpu->count();
      writer->write(&m);
    }
  }
};

template <class T>
int pongBare(int domain, const Transport& transport, PongCpu& cpu) {
  EchoListener<T> listener;
  listener.cpu = &cpu;
  Bare<T> bare(domain, transport, "rt/bench/pong", "rt/bench/ping", &listener);
  listener.writer = bare.writer;
  std::unique_lock<std::mutex> lock(listener.mutex);
  listener.cv.wait(lock, [&] { return listener.stop; });
  return 0;
}

// ---- the measuring side -----------------------------------------------------------------------

struct Figures {
  std::vector<double> rtt_us;
  double throughput{0.0};  // round trips per second with kWindow in flight
  int lost{0};
  double cpu_ms{0.0};      // this process's CPU over the whole exchange
};

double cpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())));
  return v[k];
}

// The exchange, independent of the API: send(step) publishes, waitEcho(step, timeout) returns
// when the echo of `step` (or a later one) arrived.
template <class Send, class Wait>
Figures exchange(int rounds, Send send, Wait wait_echo) {
  Figures f;
  // Warm-up doubles as the match barrier: resend until the first echo comes back (reliable
  // volatile drops what is written before the far side's reader has matched).
  std::uint64_t step = 1;
  for (int attempt = 0; attempt < 200; ++attempt) {
    send(step);
    if (wait_echo(step, 50ms)) break;
    ++step;
  }
  for (int k = 0; k < 200; ++k) {
    send(++step);
    wait_echo(step, 1000ms);
  }
  const double cpu0 = cpuSeconds();
  for (int k = 0; k < rounds; ++k) {
    const auto t0 = Clock::now();
    send(++step);
    if (!wait_echo(step, 1000ms)) {
      ++f.lost;
      continue;
    }
    f.rtt_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  // Windowed: keep kWindow samples in flight.
  const std::uint64_t first = step + 1;
  const auto t0 = Clock::now();
  std::uint64_t sent = step;
  const std::uint64_t last = step + static_cast<std::uint64_t>(rounds);
  std::uint64_t done = step;
  while (done < last) {
    while (sent < last && sent < done + kWindow) send(++sent);
    if (!wait_echo(done + 1, 1000ms)) {
      ++f.lost;
      break;
    }
    ++done;
  }
  f.throughput = static_cast<double>(done - first + 1) / std::chrono::duration<double>(Clock::now() - t0).count();
  f.cpu_ms = 1e3 * (cpuSeconds() - cpu0) / (2.0 * rounds);  // per message sent
  return f;
}

template <class T>
Figures pingRimp(int domain, const Transport& transport, int rounds) {
  rd::Node node("bench-ping", settingsFor(domain, transport));
  const rd::Topic<T> ping{"rt/bench/ping", rd::QosKind::State};
  const rd::Topic<T> pong{"rt/bench/pong", rd::QosKind::State};
  auto writer = node.createWriter(ping);
  std::uint64_t latest = 0;
  node.subscribe(pong, std::function<void(const T&)>([&](const T& m) { latest = std::max(latest, m.step()); }));
  T out;
  fill(out, 0);
  Figures f = exchange(
      rounds,
      [&](std::uint64_t step) {
        out.step(step);
        writer->publish(out);
      },
      [&](std::uint64_t step, std::chrono::milliseconds timeout) {
        const auto end = Clock::now() + timeout;
        while (latest < step) {
          const auto now = Clock::now();
          if (now >= end) return false;
          node.spinOnce(end - now);
        }
        return true;
      });
  out.step(kStop);
  for (int k = 0; k < 3; ++k) writer->publish(out);
  node.spinOnce(50ms);
  return f;
}

template <class T>
struct LatestListener : fdds::DataReaderListener {
  std::mutex mutex;
  std::condition_variable cv;
  std::uint64_t latest{0};
  void on_data_available(fdds::DataReader* reader) override {
    T m;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&m, &info) == kOk) {
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> lock(mutex);
      latest = std::max(latest, m.step());
    }
    cv.notify_all();
  }
};

template <class T>
Figures pingBare(int domain, const Transport& transport, int rounds) {
  LatestListener<T> listener;
  Bare<T> bare(domain, transport, "rt/bench/ping", "rt/bench/pong", &listener);
  T out;
  fill(out, 0);
  Figures f = exchange(
      rounds,
      [&](std::uint64_t step) {
        out.step(step);
        bare.writer->write(&out);
      },
      [&](std::uint64_t step, std::chrono::milliseconds timeout) {
        std::unique_lock<std::mutex> lock(listener.mutex);
        return listener.cv.wait_for(lock, timeout, [&] { return listener.latest >= step; });
      });
  out.step(kStop);
  for (int k = 0; k < 3; ++k) bare.writer->write(&out);
  std::this_thread::sleep_for(50ms);
  return f;
}

// Starts this binary again: `--pong ...` echoes, `--ping ...` measures and writes its figures
// to a file. Both sides are fresh processes: a process's Fast DDS keeps the XML profiles it
// loaded first, so one process cannot hold the loopback and the shm participant profiles.
pid_t startSelf(const std::string& self, const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    std::vector<char*> argv{const_cast<char*>(self.c_str())};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(self.c_str(), argv.data());
    std::_Exit(127);
  }
  return pid;
}

bool reap(pid_t pid, std::chrono::seconds timeout) {
  int status = 0;
  const auto end = Clock::now() + timeout;
  while (Clock::now() < end) {
    if (waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) && WEXITSTATUS(status) == 0;
    std::this_thread::sleep_for(10ms);
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return false;
}

template <class T>
int ping(const std::string& api, const char* type_name, int domain, const Transport& transport, int rounds,
         const std::string& out_file) {
  const Figures f = api == "rimp" ? pingRimp<T>(domain, transport, rounds) : pingBare<T>(domain, transport, rounds);
  T sample;
  fill(sample, 1);
  char line[512];
  std::snprintf(line, sizeof line,
                "%-9s %-12s %-5s %5zu B  p50 %7.1f us  p99 %7.1f us  %7.0f round trips/s (%6.2f MB/s each way)  "
                "lost %d  CPU/message: ping %.3f ms",
                transport.label.c_str(), type_name, api.c_str(), serializedSize(sample), percentile(f.rtt_us, 0.5),
                percentile(f.rtt_us, 0.99), f.throughput,
                f.throughput * static_cast<double>(serializedSize(sample)) / 1e6, f.lost, f.cpu_ms);
  std::ofstream(out_file) << line;
  return 0;
}

void row(const std::string& self, const std::string& type_name, const std::string& api, int domain,
         const Transport& transport, int rounds) {
  const std::string tag = "/tmp/rimp-bench-dds-" + std::to_string(::getpid());
  const std::string d = std::to_string(domain);
  const pid_t pong = startSelf(self, {"--pong", api, type_name, d, transport.profile, transport.dir, tag + ".pong"});
  const pid_t pinger = startSelf(self, {"--ping", api, type_name, d, transport.profile, transport.dir, tag + ".ping",
                                        std::to_string(rounds)});
  const bool ping_ok = reap(pinger, std::chrono::seconds(120));
  reap(pong, std::chrono::seconds(5));
  std::string line;
  double pong_cpu = std::nan("");
  std::getline(std::ifstream(tag + ".ping"), line);
  std::ifstream(tag + ".pong") >> pong_cpu;
  std::filesystem::remove(tag + ".ping");
  std::filesystem::remove(tag + ".pong");
  if (!ping_ok || line.empty()) {
    std::printf("%-9s %-12s %-5s FAILED (the ping side did not finish)\n", transport.label.c_str(), type_name.c_str(),
                api.c_str());
  } else {
    std::printf("%s, pong %.3f ms\n", line.c_str(), pong_cpu);
  }
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  spdlog::set_level(spdlog::level::warn);
  const std::string source_dds = RIMP_SOURCE_DIR "/deploy/dds";
  if (argc == 9 && std::string(argv[1]) == "--ping") {
    const std::string api = argv[2], type = argv[3];
    const Transport transport{argv[5], argv[5], argv[6]};
    if (type == "RobotState")
      return ping<msg::RobotState>(api, "RobotState", std::atoi(argv[4]), transport, std::atoi(argv[8]), argv[7]);
    return ping<msg::LaserScan>(api, "LaserScan360", std::atoi(argv[4]), transport, std::atoi(argv[8]), argv[7]);
  }
  if (argc == 8 && std::string(argv[1]) == "--pong") {
    const std::string api = argv[2], type = argv[3];
    const int domain = std::atoi(argv[4]);
    const Transport transport{argv[5], argv[5], argv[6]};
    PongCpu cpu{argv[7]};
    if (type == "RobotState") return api == "rimp" ? pongRimp<msg::RobotState>(domain, transport, cpu)
                                                   : pongBare<msg::RobotState>(domain, transport, cpu);
    return api == "rimp" ? pongRimp<msg::LaserScan>(domain, transport, cpu)
                         : pongBare<msg::LaserScan>(domain, transport, cpu);
  }
  int rounds = 5000;
  int domain = 210;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--rounds" && i + 1 < argc) {
      rounds = std::atoi(argv[++i]);
    } else if (a == "--domain" && i + 1 < argc) {
      domain = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: bench_dds [--rounds N] [--domain D]\n");
      return 2;
    }
  }
  if (rounds < 1 || domain < 0 || domain > 232) {
    std::fprintf(stderr, "bench_dds: --rounds must be >= 1 and --domain 0..232\n");
    return 2;
  }
  const std::string self = std::filesystem::canonical("/proc/self/exe").string();
  std::printf("bench_dds: ping-pong between two processes, %d rounds each (latency: 1 in flight; throughput: %d in "
              "flight), QoS rimp_state_lockstep (reliable, keep-last 8), domain %d\n",
              rounds, kWindow, domain);
  {
    // Other work on the machine moves every figure here: say how loaded it was.
    std::string load;
    std::getline(std::ifstream("/proc/loadavg"), load);
    std::printf("bench_dds: load average %s, %u hardware threads\n", load.c_str(), std::thread::hardware_concurrency());
  }
  const Transport loopback{"loopback", "loopback", source_dds};
  const Transport shm = shmTransport(source_dds);
  for (const Transport& t : {loopback, shm}) {
    for (const char* type : {"RobotState", "LaserScan360"})
      for (const char* api : {"bare", "rimp"}) row(self, type, api, domain, t, rounds);
  }
  std::filesystem::remove_all(shm.dir);
  std::printf("bench_dds: compare rimp with bare (the wrapper's cost) and loopback with shm (the transport's); "
              "the whole system's time per step is in deploy/bench_system.sh\n");
  return 0;
}
