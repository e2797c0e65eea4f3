// Web process benchmarks.
//
// BM_DashboardFanout: the dashboard server with N WebSocket clients (a child process,
// so the parent's CPU time is the server's and the publisher's) while a scripted
// "running scenario" publishes AttentionState at 100 Hz and WorldTruth / JointState /
// SpatialFacts at 60 Hz through the real WebNode on the in-process transport.
// Counters: server_cpu_share (CPU seconds of the parent per wall second: share of
// one core), p50/p99 latency in ms from publication (AttentionState.stamp_ns holds
// the wall clock at publish) to arrival at a client, frames per client per second.
// The baseline is the same publisher and node with no client connected.
//
// BM_RecordMessages: the MCAP recorder path per message (JSON conversion + chunked
// write) for a JointState and a WorldTruth, in messages/s and bytes/s; the baseline
// BM_RawFileWrite writes the same bytes with std::ofstream alone.
#include <benchmark/benchmark.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>
#include <utility>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "heed/core/config.hpp"
#include "heed/core/inproc_transport.hpp"
#include "heed/core/message_json.hpp"
#include "heed/mcap/mcap.hpp"
#include "heed/web/server.hpp"
#include "heed/web/web_node.hpp"

using namespace heed;
using nlohmann::json;
namespace beast = boost::beast;
namespace net = boost::asio;
using namespace std::chrono;

namespace {

std::int64_t wall_ns() { return duration_cast<nanoseconds>(system_clock::now().time_since_epoch()).count(); }

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

msg::WorldTruth sample_world(double t) {
  msg::WorldTruth w;
  w.stamp_ns = wall_ns();
  w.fixtures.push_back({"table", "table", {{0.7, 0, 0.35}, {0, 0, 0, 1}}, {0.8, 1.4, 0.7}});
  w.fixtures.push_back({"basket", "basket", {{0.6, -0.5, 0.78}, {0, 0, 0, 1}}, {0.25, 0.25, 0.15}});
  for (int i = 0; i < 3; ++i) {
    msg::ObjectTruth o;
    o.id = "object_" + std::to_string(i);
    o.pose.position = {0.5 + 0.1 * i, 0.2, 0.75};
    w.objects.push_back(o);
  }
  for (int i = 0; i < 8; ++i) w.robot_links.push_back(msg::Pose{{0.1 * i, std::sin(t), 0.75}, {0, 0, 0, 1}});
  msg::HumanTruth h;
  h.id = "alice";
  for (int j = 0; j < 15; ++j) h.joints.push_back({"joint_" + std::to_string(j), {1.5, 0.1 * j, 1.0}});
  w.humans.push_back(h);
  return w;
}

// The clients: in a child process; each reads frames and records latency of frames
// that carry an attention state. Writes "frames p50_ms p99_ms" to `fd`.
[[noreturn]] void run_clients(int port, int clients, double seconds, int fd) {
  net::io_context ioc;
  std::vector<std::unique_ptr<beast::websocket::stream<beast::tcp_stream>>> streams;
  std::vector<beast::flat_buffer> buffers(static_cast<std::size_t>(clients));
  std::vector<double> latencies;
  std::int64_t frames = 0;
  for (int i = 0; i < clients; ++i) {
    auto ws = std::make_unique<beast::websocket::stream<beast::tcp_stream>>(ioc);
    beast::get_lowest_layer(*ws).connect(
        net::ip::tcp::endpoint(net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)));
    ws->read_message_max(64 << 20);
    ws->handshake("127.0.0.1", "/ws");
    streams.push_back(std::move(ws));
  }
  const auto end = steady_clock::now() + duration<double>(seconds);
  const auto warmup = steady_clock::now() + milliseconds(300);
  std::function<void(std::size_t)> read = [&](std::size_t i) {
    streams[i]->async_read(buffers[i], [&, i](beast::error_code ec, std::size_t n) {
      if (ec) return;
      const auto now = wall_ns();
      const auto text = beast::buffers_to_string(buffers[i].data());
      buffers[i].consume(n);
      if (steady_clock::now() > warmup && text.starts_with(R"({"type":"frame")")) {
        ++frames;
        const auto at = text.find(R"("attention":{)");
        if (at != std::string::npos) {
          const auto key = text.find(R"("stamp_ns":)", at);
          if (key != std::string::npos) {
            const auto stamp = std::stoll(text.substr(key + 11, 20));
            latencies.push_back(static_cast<double>(now - stamp) / 1e6);
          }
        }
      }
      if (steady_clock::now() < end) read(i);
    });
  };
  for (std::size_t i = 0; i < streams.size(); ++i) read(i);
  ioc.run_for(duration_cast<steady_clock::duration>(duration<double>(seconds + 1)));
  std::sort(latencies.begin(), latencies.end());
  auto pct = [&](double p) {
    return latencies.empty() ? -1.0 : latencies[static_cast<std::size_t>(p * static_cast<double>(latencies.size() - 1))];
  };
  const std::string out = std::to_string(frames) + " " + std::to_string(pct(0.5)) + " " + std::to_string(pct(0.99)) + "\n";
  (void)!write(fd, out.data(), out.size());
  _exit(0);
}

void BM_DashboardFanout(benchmark::State& state) {
  const int clients = static_cast<int>(state.range(0));
  constexpr double kSeconds = 4.0;
  const auto config = config::Config::load_default();
  for (auto _ : state) {
    auto bus = transport::make_bus();
    transport::InprocTransport web_transport(bus, "web");
    transport::InprocTransport source(bus, "source");
    web::ServerOptions options;
    options.http_port = 0;
    options.foxglove_port = -1;
    options.stream_rate_hz = 60;
    web::WebServer server(options);
    web::WebNode node(web_transport, server, {"tok", {}, 60.0, "."}, config);
    if (!server.start().ok()) {
      state.SkipWithError("server did not start");
      return;
    }
    int pipefd[2];
    if (pipe(pipefd) != 0) return;
    pid_t child = -1;
    if (clients > 0) {
      child = fork();
      if (child == 0) {
        close(pipefd[0]);
        run_clients(server.http_port(), clients, kSeconds, pipefd[1]);
      }
    }
    close(pipefd[1]);
    auto attention = source.writer<msg::AttentionState>();
    auto world = source.writer<msg::WorldTruth>();
    auto joints = source.writer<msg::JointState>();
    auto facts = source.writer<msg::SpatialFacts>();
    std::this_thread::sleep_for(milliseconds(200));  // clients connect
    const double cpu0 = cpu_seconds();
    const auto t0 = steady_clock::now();
    auto next = t0;
    std::int64_t tick = 0;
    while (steady_clock::now() - t0 < duration<double>(kSeconds)) {
      next += milliseconds(10);
      msg::AttentionState a;
      a.tick = ++tick;
      a.stamp_ns = wall_ns();
      a.behaviours[static_cast<std::size_t>(tick % 7)].activated = true;
      attention.publish(a);
      if (tick % 3 != 0) {  // about 66 Hz
        world.publish(sample_world(static_cast<double>(tick) * 0.01));
        msg::JointState j;
        j.stamp_ns = a.stamp_ns;
        joints.publish(j);
        msg::SpatialFacts f;
        f.stamp_ns = a.stamp_ns;
        f.humans.resize(1);
        facts.publish(f);
      }
      web_transport.poll();
      node.pump();
      std::this_thread::sleep_until(next);
    }
    const double wall = duration<double>(steady_clock::now() - t0).count();
    const double cpu = cpu_seconds() - cpu0;
    state.counters["server_cpu_share"] = cpu / wall;
    if (child > 0) {
      char buf[128] = {};
      const auto n = read(pipefd[0], buf, sizeof buf - 1);
      waitpid(child, nullptr, 0);
      double frames = 0, p50 = 0, p99 = 0;
      if (n > 0 && std::sscanf(buf, "%lf %lf %lf", &frames, &p50, &p99) == 3) {
        state.counters["frames_per_client_s"] = frames / clients / (kSeconds - 0.3);
        state.counters["latency_p50_ms"] = p50;
        state.counters["latency_p99_ms"] = p99;
      }
    }
    close(pipefd[0]);
    state.counters["frames_dropped"] = static_cast<double>(server.stats().frames_dropped);
    server.stop();
  }
}
BENCHMARK(BM_DashboardFanout)->Arg(0)->Arg(20)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

template <class T> T sample_message();
template <> msg::JointState sample_message() {
  msg::JointState j;
  for (int i = 0; i < 7; ++i) j.position[static_cast<std::size_t>(i)] = 0.123456789 * i;
  return j;
}
template <> msg::WorldTruth sample_message() { return sample_world(0.5); }

template <class T> void BM_RecordMessages(benchmark::State& state) {
  const auto file = std::filesystem::temp_directory_path() / "heed_web_bench.mcap";
  mcap::Writer writer;
  if (!writer.open(file).ok()) return;
  const auto topic = transport::TopicOf<T>::value;
  const auto channel = writer.add_channel(writer.add_schema(std::string(msg::schema_name(topic)), "jsonschema",
                                                            msg::json_schema(topic)),
                                          std::string(transport::topic_info(topic).name), "json");
  auto sample = sample_message<T>();
  std::int64_t bytes = 0, t = 0;
  for (auto _ : state) {
    sample.stamp_ns = ++t;
    const auto text = json(sample).dump();
    bytes += static_cast<std::int64_t>(text.size());
    benchmark::DoNotOptimize(writer.write(channel, t, t, text));
  }
  (void)writer.close();
  state.SetItemsProcessed(state.iterations());
  state.SetBytesProcessed(bytes);
  state.counters["message_bytes"] = static_cast<double>(bytes) / static_cast<double>(state.iterations());
  std::filesystem::remove(file);
}
BENCHMARK_TEMPLATE(BM_RecordMessages, msg::JointState);
BENCHMARK_TEMPLATE(BM_RecordMessages, msg::WorldTruth);

template <class T> void BM_RawFileWrite(benchmark::State& state) {
  const auto file = std::filesystem::temp_directory_path() / "heed_web_bench.raw";
  std::ofstream out(file, std::ios::binary);
  auto sample = sample_message<T>();
  const auto text = json(sample).dump();
  for (auto _ : state) out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  state.SetItemsProcessed(state.iterations());
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(text.size()));
  std::filesystem::remove(file);
}
BENCHMARK_TEMPLATE(BM_RawFileWrite, msg::JointState);
BENCHMARK_TEMPLATE(BM_RawFileWrite, msg::WorldTruth);

}  // namespace

BENCHMARK_MAIN();
