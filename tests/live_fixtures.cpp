#include "tests/live_fixtures.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "tests/alloc_counter.hpp"
#include "tests/socket_waits.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {

sim::VmcFramePoses unity_t_pose() {
    sim::VmcFramePoses f;
    using B = HumanoidBone;
    auto at = [&f](B b, float x, float y, float z) { f.bones[static_cast<int>(b)].p = {x, y, z}; };
    at(B::hips, 0, 1.0f, 0);
    at(B::spine, 0, 0.1f, 0);
    at(B::chest, 0, 0.15f, 0);
    at(B::upper_chest, 0, 0.15f, 0);
    at(B::neck, 0, 0.1f, 0);
    at(B::head, 0, 0.1f, 0);
    for (float side : {-1.0f, 1.0f}) {  // left, then right
        const bool left = side < 0;
        at(left ? B::left_upper_leg : B::right_upper_leg, side * 0.1f, -0.05f, 0);
        at(left ? B::left_lower_leg : B::right_lower_leg, 0, -0.43f, 0);
        at(left ? B::left_foot : B::right_foot, 0, -0.42f, 0);
        at(left ? B::left_toes : B::right_toes, 0, -0.06f, 0.12f);
        at(left ? B::left_shoulder : B::right_shoulder, side * 0.03f, 0.1f, 0);
        at(left ? B::left_upper_arm : B::right_upper_arm, side * 0.12f, 0, 0);
        at(left ? B::left_lower_arm : B::right_lower_arm, side * 0.28f, 0, 0);
        at(left ? B::left_hand : B::right_hand, side * 0.25f, 0, 0);
        at(left ? B::left_middle_proximal : B::right_middle_proximal, side * 0.09f, 0, 0);
    }
    return f;
}

std::vector<stream::SkeletonFrame> capture(stream::Source& source, std::size_t count,
                                           std::chrono::milliseconds patience) {
    CapturePort port;
    std::stop_source stop;
    std::jthread runner([&] { source.run(port, stop.get_token()); });
    for (auto until = std::chrono::steady_clock::now() + patience;
         port.size() < count && std::chrono::steady_clock::now() < until;)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    stop.request_stop();
    runner.join();
    return port.frames();
}

void EventLog::attach(stream::Source& source) {
    source.on_event([this](const stream::SourceEvent& e) {
        std::lock_guard lock(mutex);
        events.push_back(e);
    });
}

std::vector<std::string> EventLog::kinds() const {
    std::lock_guard lock(mutex);
    std::vector<std::string> out;
    for (const auto& e : events) out.push_back(e.kind);
    return out;
}

int EventLog::count(const std::string& kind) const {
    std::lock_guard lock(mutex);
    int n = 0;
    for (const auto& e : events) n += e.kind == kind;
    return n;
}

std::string EventLog::detail_of(const std::string& kind) const {
    std::lock_guard lock(mutex);
    std::string out;
    for (const auto& e : events)
        if (e.kind == kind) out = e.detail;
    return out;
}

namespace {

void put_padded(std::vector<std::uint8_t>& out, const std::string& s) {
    out.insert(out.end(), s.begin(), s.end());
    out.push_back(0);
    while (out.size() % 4) out.push_back(0);
}
void put_be32(std::vector<std::uint8_t>& out, std::uint32_t v) {
    for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<std::uint8_t>(v >> shift));
}

}  // namespace

std::vector<std::uint8_t> osc_message(const std::string& address, const std::vector<OscArgument>& arguments) {
    std::vector<std::uint8_t> out;
    put_padded(out, address);
    std::string tags = ",";
    for (const auto& a : arguments)
        tags += std::holds_alternative<float>(a) ? 'f' : std::holds_alternative<std::int32_t>(a) ? 'i' : 's';
    put_padded(out, tags);
    for (const auto& a : arguments) {
        if (const float* f = std::get_if<float>(&a)) {
            std::uint32_t bits = 0;
            std::memcpy(&bits, f, 4);
            put_be32(out, bits);
        } else if (const std::int32_t* i = std::get_if<std::int32_t>(&a)) {
            put_be32(out, static_cast<std::uint32_t>(*i));
        } else {
            put_padded(out, std::get<std::string>(a));
        }
    }
    return out;
}

std::vector<std::uint8_t> osc_bundle(const std::vector<std::vector<std::uint8_t>>& elements) {
    std::vector<std::uint8_t> out;
    put_padded(out, "#bundle");
    put_be32(out, 0);
    put_be32(out, 1);  // the time tag "immediately"
    for (const auto& e : elements) {
        put_be32(out, static_cast<std::uint32_t>(e.size()));
        out.insert(out.end(), e.begin(), e.end());
    }
    return out;
}

std::vector<std::uint8_t> vmc_bone(const std::string& name, const UnityPose& pose) {
    return osc_message("/VMC/Ext/Bone/Pos",
                       {name, pose.p[0], pose.p[1], pose.p[2], pose.q[0], pose.q[1], pose.q[2], pose.q[3]});
}

std::int64_t counter(const stream::Source& source, const std::string& name) {
    for (const auto& [n, v] : source.counters())
        if (n == name) return v;
    return -1;
}

RunAllocations allocations_while_running(stream::Source& source, std::size_t count,
                                         const std::function<void(std::size_t)>& send) {
    using namespace std::chrono_literals;
    CountingPort port;
    std::stop_source stop;
    std::jthread runner([&] { source.run(port, stop.get_token()); });
    send(1);
    while (port.count.load() < 2) std::this_thread::sleep_for(1ms);  // "connected" reported, the run under way
    const std::uint64_t before = allocations();
    for (std::size_t i = 2; i < count; ++i) {
        if (i == 150) send(140);  // late: numbered -1 and skipped
        send(i);
        std::this_thread::sleep_for(200us);
    }
    for (auto until = std::chrono::steady_clock::now() + 5s;
         port.count.load() < static_cast<std::int64_t>(count) && std::chrono::steady_clock::now() < until;)
        std::this_thread::sleep_for(1ms);
    const std::uint64_t after = allocations();
    stop.request_stop();
    runner.join();
    RunAllocations run{port.count.load(), after - before, {}};
    for (std::size_t k = 0; k < run.frames_of.size(); ++k) run.frames_of[k] = port.of[k].load();
    return run;
}

int free_local_port(int type) {
    const int fd = ::socket(AF_INET, type, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
    socklen_t len = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    ::close(fd);
    return ntohs(a.sin_port);
}

KinedexProcess::KinedexProcess(const std::string& args, bool piped_stdin) {
    static int n = 0;
    const std::string tag = std::to_string(++n);
    const std::filesystem::path dir = scratch_dir("kinedex_processes");
    out_ = dir / ("out" + tag), err_ = dir / ("err" + tag);
    int in[2] = {-1, -1};
    if (piped_stdin && ::pipe(in) != 0) throw std::runtime_error("pipe");
    pid_ = ::fork();
    if (pid_ == 0) {
        if (piped_stdin)
            ::dup2(in[0], 0);
        else
            ::dup2(::open("/dev/null", O_RDONLY), 0);
        ::dup2(::open(out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644), 1);
        ::dup2(::open(err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644), 2);
        const std::string cmd = std::string("exec ") + KINEDEX_BINARY + " " + args;
        ::execl("/bin/sh", "sh", "-c", cmd.c_str(), nullptr);
        ::_exit(127);
    }
    if (piped_stdin) {
        ::close(in[0]);
        stdin_ = in[1];
    }
}

KinedexProcess::~KinedexProcess() {
    if (pid_ > 0 && !waited_) interrupt();
    if (stdin_ >= 0) ::close(stdin_);
}

void KinedexProcess::write_line(const std::string& line) const {
    const std::string l = line + "\n";
    ASSERT_EQ(::write(stdin_, l.data(), l.size()), static_cast<ssize_t>(l.size()));
}

int KinedexProcess::interrupt() {
    ::kill(pid_, SIGINT);
    return wait();
}

int KinedexProcess::wait() {
    int status = 0;
    ::waitpid(pid_, &status, 0);
    waited_ = true;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void expect_listening(int port, int type) {
    EXPECT_TRUE(wait_until_bound(port, type)) << "nothing listens on port " << port << " after 20 s";
}

void expect_all_read(const KinedexProcess& receiver) {
    EXPECT_TRUE(wait_until_read(receiver.pid())) << "the receiver left data unread for 20 s";
}

namespace {
std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p);
    return {std::istreambuf_iterator<char>(in), {}};
}
}  // namespace

std::string KinedexProcess::out() const {
    return slurp(out_);
}
std::string KinedexProcess::err() const {
    return slurp(err_);
}

StreamedLines parse_json_lines(const std::string& text) {
    StreamedLines s;
    std::stringstream lines(text);
    for (std::string line; std::getline(lines, line);) {
        const auto j = nlohmann::json::parse(line);
        if (j.contains("trigger")) s.triggers.push_back({j["trigger"], j["frame"], j.value("performer", "")});
        if (j.contains("event")) s.events.push_back(j["event"]);
        if (j.contains("summary")) s.summary = j["summary"];
    }
    return s;
}

void expect_same_triggers(const std::vector<StreamedTrigger>& want, const std::vector<StreamedTrigger>& got,
                          int frames) {
    auto missing = [frames](const std::vector<StreamedTrigger>& a, const std::vector<StreamedTrigger>& b) {
        int n = 0;
        for (const StreamedTrigger& t : a)
            n += std::none_of(b.begin(), b.end(), [&](const StreamedTrigger& u) {
                return u.name == t.name && std::abs(u.frame - t.frame) <= frames;
            });
        return n;
    };
    EXPECT_GE(want.size(), 1u);
    std::string listing;
    for (const StreamedTrigger& t : want) listing += " " + t.name + "@" + std::to_string(t.frame);
    listing += " | streamed:";
    for (const StreamedTrigger& t : got) listing += " " + t.name + "@" + std::to_string(t.frame);
    EXPECT_EQ(missing(want, got), 0) << "replay:" << listing;
    EXPECT_EQ(missing(got, want), 0) << "replay:" << listing;
}

std::string sim_session(const std::filesystem::path& folder, const std::string& name, int seed, int seconds) {
    const std::string path = (folder / name).string();
    if (!std::filesystem::exists(path)) {
        const std::string args =
            "sim -o " + path + " --seed " + std::to_string(seed) + " --seconds " + std::to_string(seconds);
        EXPECT_EQ(run_kinedex(args).status, 0);
    }
    return path;
}

std::string sim_action_patterns(const std::filesystem::path& folder) {
    const std::string a = sim_session(folder, "perf_a.bvh", 3, 40);
    const std::string labels = std::filesystem::path(a).replace_extension(".labels.tsv").string();
    std::string list;
    for (const std::string c : kSimActions) {
        const std::string out = (folder / ("p_" + c + ".json")).string();
        if (!std::filesystem::exists(out)) {
            const std::string args = "learn --labels " + labels + " --class " + c + " --name " + c + " -o " + out;
            EXPECT_EQ(run_kinedex(args).status, 0);
        }
        list += " " + out;
    }
    return list;
}

StreamedLines replay_lines(const std::string& clip, const std::string& patterns) {
    const CliRun r = run_kinedex("replay " + clip + " --speed max --json --patterns" + patterns);
    EXPECT_EQ(r.status, 0) << r.err;
    return parse_json_lines(r.out);
}

StreamedLines stream_while_sending(const std::string& scheme, const std::string& patterns, const std::string& clip,
                                   const std::string& send_options, const std::string& device_options) {
    const int number = free_local_port(SOCK_DGRAM);
    const std::string port = std::to_string(number);
    KinedexProcess receiver("stream --device " + scheme + ":" + port + device_options + " --patterns" + patterns +
                            " --json");
    expect_listening(number, SOCK_DGRAM);
    const CliRun sent = run_kinedex("send --to " + scheme + ":127.0.0.1:" + port + " " + clip + " " + send_options);
    EXPECT_EQ(sent.status, 0) << sent.err;
    expect_all_read(receiver);
    EXPECT_EQ(receiver.interrupt(), 0) << receiver.err();
    return parse_json_lines(receiver.out());
}

StreamedLines stream_while_serving(const std::string& scheme, const std::string& patterns, const std::string& clip,
                                   const std::string& send_options) {
    const int number = free_local_port(SOCK_DGRAM);
    const std::string port = std::to_string(number);
    KinedexProcess server("send --to " + scheme + ":127.0.0.1:" + port + " " + clip + " " + send_options);
    expect_listening(number, SOCK_DGRAM);
    KinedexProcess receiver("stream --device " + scheme + ":127.0.0.1:" + port + "?wait=20 --patterns" + patterns +
                            " --json");
    EXPECT_EQ(server.wait(), 0) << server.err();
    expect_all_read(receiver);
    EXPECT_EQ(receiver.interrupt(), 0) << receiver.err();
    return parse_json_lines(receiver.out());
}

KickClip hdm05_kick(const std::filesystem::path& folder) {
    const std::string hdm = data_dir() + "/hdm05/train/6/";
    KickClip kick;
    std::string clips;
    for (const auto& e : std::filesystem::directory_iterator(hdm)) {
        const std::string name = e.path().filename().string();
        for (const char* take : {"HDM_bd_kickLFront1Reps_001", "HDM_bd_kickLFront1Reps_002",
                                 "HDM_bd_kickLFront1Reps_003", "HDM_bd_kickLFront1Reps_004"})
            if (name.starts_with(take)) clips.append(1, ' ').append(e.path().string());
        if (name.starts_with("HDM_bd_kickLFront1Reps_005")) kick.clip = e.path().string();
    }
    EXPECT_FALSE(kick.clip.empty()) << "no HDM_bd_kickLFront1Reps_005 in " << hdm;
    const std::string out = (folder / "kick_bd.json").string();
    EXPECT_EQ(run_kinedex("learn --name kick -o " + out + clips).status, 0);
    kick.patterns = " " + out;
    return kick;
}

}  // namespace kinedex::test
