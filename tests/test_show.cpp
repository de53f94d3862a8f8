// kinedex show as a user runs it: a process on a fresh folder, its page's requests through
// the guard (an HTTP client), its outputs at a liblo receiver, its control in from a liblo
// sender, takes kept and learned from, and the process killed (SIGKILL) in the middle of
// writes and started again on the same folder.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <lo/lo.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <thread>

#include "kinedex/core/offline/show_folder.hpp"
#include "kinedex/core/offline/text.hpp"
#include "kinedex/stream/armed_sinks.hpp"
#include "tests/test_support.hpp"

// Last: it brings <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>

namespace kinedex::test {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using json = nlohmann::json;

fs::path scratch() {
    return scratch_dir("kinedex_show");
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    return {std::istreambuf_iterator<char>(in), {}};
}

// A sim performer (with squats) and a pattern learned from it, made once.
const std::string& sim_file() {
    static const std::string path = [] {
        const std::string p = (scratch() / "perf.bvh").string();
        EXPECT_EQ(run_kinedex("sim -o " + p + " --seed 3 --seconds 12 --actions squat,wave,clap").status, 0);
        return p;
    }();
    return path;
}
const std::string& squat_pattern() {
    static const std::string path = [] {
        const std::string p = (scratch() / "squat.json").string();
        const std::string labels = fs::path(sim_file()).replace_extension(".labels.tsv").string();
        EXPECT_EQ(run_kinedex("learn --labels " + labels + " --class squat --name squat -o " + p).status, 0);
        return p;
    }();
    return path;
}

// A liblo server on a free loopback port keeping the address and first string of each message.
class Receiver {
public:
    Receiver() {
        server_ = lo_server_thread_new_with_proto(nullptr, LO_UDP, nullptr);
        lo_server_thread_add_method(server_, nullptr, nullptr, &Receiver::handle, this);
        lo_server_thread_start(server_);
    }
    ~Receiver() {
        lo_server_thread_stop(server_);
        lo_server_thread_free(server_);
    }
    std::string target() const { return "127.0.0.1:" + std::to_string(lo_server_thread_get_port(server_)); }
    std::vector<std::pair<std::string, std::string>> got() {
        std::lock_guard lock(mutex_);
        return got_;
    }
    std::size_t count(const std::string& path) {
        std::size_t n = 0;
        for (const auto& [p, s] : got()) n += p == path;
        return n;
    }

private:
    static int handle(const char* path, const char* types, lo_arg** argv, int argc, lo_message, void* self) {
        auto* r = static_cast<Receiver*>(self);
        std::lock_guard lock(r->mutex_);
        r->got_.emplace_back(path,
                             argc > 0 && types[0] == 's' ? std::string(reinterpret_cast<const char*>(argv[0])) : "");
        return 0;
    }
    lo_server_thread server_;
    std::mutex mutex_;
    std::vector<std::pair<std::string, std::string>> got_;
};

// `kinedex show DIR --replay the sim performer` in the background, its address read from stdout.
class ShowProcess {
public:
    ShowProcess(const fs::path& dir, const std::string& args = "", bool expect_start = true) {
        static int n = 0;
        out_ = scratch() / ("show_out" + std::to_string(++n));
        err_ = scratch() / ("show_err" + std::to_string(n));
        const std::string cmd = std::string("exec ") + KINEDEX_BINARY + " show " + dir.string() + " --replay " +
                                sim_file() + " --loop --speed 4 --port 0 --control-port 0 " + args;
        pid_ = ::fork();
        if (pid_ == 0) {
            ::dup2(::open("/dev/null", O_RDONLY), 0);
            ::dup2(::open(out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644), 1);
            ::dup2(::open(err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644), 2);
            ::execl("/bin/sh", "sh", "-c", cmd.c_str(), nullptr);
            ::_exit(127);
        }
        if (!expect_start) return;
        const std::regex line(
            R"(http://127\.0\.0\.1:(\d+)/show\.html\?token=([0-9a-f]+).*osc\.udp://127\.0\.0\.1:(\d+))");
        for (int i = 0; i < 200; ++i) {
            std::smatch m;
            const std::string text = slurp(out_) + slurp(err_);
            if (std::regex_search(text, m, line)) {
                port_ = std::stoi(m[1]), token_ = m[2], control_port_ = std::stoi(m[3]);
                return;
            }
            std::this_thread::sleep_for(50ms);
        }
        ADD_FAILURE() << "the show did not start: " << slurp(out_) << slurp(err_);
    }
    ~ShowProcess() {
        if (pid_ > 0 && !waited_) {
            ::kill(pid_, SIGINT);
            wait();
        }
    }
    int wait() {
        int status = 0;
        ::waitpid(pid_, &status, 0);
        waited_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    void kill9() {
        ::kill(pid_, SIGKILL);
        wait();
    }
    std::string err() const { return slurp(err_); }
    std::string out() const { return slurp(out_); }
    int control_port() const { return control_port_; }

    std::pair<int, json> request(const std::string& method, const std::string& path, const json& body = nullptr,
                                 bool with_token = true, const std::string& host = "") const {
        httplib::Client c("127.0.0.1", port_);
        c.set_read_timeout(10, 0);
        httplib::Headers h;
        if (with_token) h.emplace("X-Kinedex-Token", token_);
        if (!host.empty()) h.emplace("Host", host);
        const auto r = method == "GET" ? c.Get(path, h) : c.Post(path, h, body.dump(), "application/json");
        if (!r) return {-1, nullptr};
        return {r->status, json::parse(r->body, nullptr, false)};
    }
    json get(const std::string& path) const { return request("GET", path).second; }
    std::pair<int, json> post(const std::string& path, const json& body) const { return request("POST", path, body); }
    json show() const { return get("/api/state")["show"]; }

private:
    pid_t pid_ = -1;
    bool waited_ = false;
    fs::path out_, err_;
    int port_ = 0, control_port_ = 0;
    std::string token_;
};

fs::path fresh_folder(const std::string& name, bool with_squat = true) {
    const fs::path dir = scratch() / name;
    fs::remove_all(dir);
    fs::create_directories(dir / "patterns");
    if (with_squat) fs::copy_file(squat_pattern(), dir / "patterns" / "squat.json");
    return dir;
}

template <class Pred>
bool eventually(Pred pred, std::chrono::milliseconds within = 5s) {
    for (auto until = std::chrono::steady_clock::now() + within; std::chrono::steady_clock::now() < until;) {
        if (pred()) return true;
        std::this_thread::sleep_for(20ms);
    }
    return pred();
}

const json* pattern_in(const json& show, const std::string& name) {
    for (const json& p : show["patterns"])
        if (p["name"] == name) return &p;
    return nullptr;
}

TEST(ShowCli, EveryRequestGoesThroughTheGuard) {
    ShowProcess show(fresh_folder("guard", false));
    EXPECT_EQ(show.request("GET", "/api/state", nullptr, false).first, 403);
    EXPECT_NE(show.request("GET", "/api/state", nullptr, true, "evil.example:80").first, 200);
    EXPECT_NE(show.request("POST", "/api/show/arm", {{"armed", false}}, false).first, 200);
    EXPECT_TRUE(show.show()["armed"].get<bool>());  // refused changes changed nothing
    const auto [status, body] = show.post("/api/show/arm", {{"armed", "no"}});
    EXPECT_EQ(status, 400);
    EXPECT_NE(body["error"].get<std::string>().find("armed"), std::string::npos);
    const auto [s2, b2] = show.post("/api/show/pattern", {{"name", "nothing"}, {"enabled", false}});
    EXPECT_EQ(s2, 400);
    EXPECT_NE(b2["error"].get<std::string>().find("no pattern named 'nothing'"), std::string::npos);
}

// A show disarmed sets its outputs that hold a value back to rest (MIDI CCs to 0:
// MidiSink::rest, tested over JACK in MidiOverJack.ACcFollowsTheFirstPerformerOnly), once per
// disarming, and passes no tick while disarmed.
TEST(ArmedSinks, DisarmingRestsTheOutputsOnceAndPassesNoTick) {
    struct Counting final : stream::Sink {
        void trigger(const stream::Trigger&, const Pattern&, double) override { ++triggers; }
        void continuous(const stream::Continuous&, std::span<const Pattern>) override { ++ticks; }
        void rest() override { ++rests; }
        int triggers = 0, ticks = 0, rests = 0;
    };
    auto counting = std::make_shared<Counting>();
    stream::ArmedSinks armed(true);
    armed.set_sinks({counting});
    Pattern p;
    p.name = "wave";
    armed.continuous({}, {});
    armed.set_armed(false);
    EXPECT_EQ(counting->rests, 1);
    armed.set_armed(false);
    EXPECT_EQ(counting->rests, 1) << "disarmed already: nothing moved since";
    armed.continuous({}, {});
    armed.trigger({}, p, 0);
    EXPECT_EQ(counting->ticks, 1);
    EXPECT_EQ(counting->triggers, 0);
    armed.set_armed(true);
    armed.continuous({}, {});
    EXPECT_EQ(counting->ticks, 2);
    EXPECT_EQ(counting->rests, 1) << "arming rests nothing";
}

TEST(ShowCli, CuesReachTheReceiverOnlyWhileArmedAndTheSwitchSurvivesARestart) {
    Receiver r;
    const fs::path dir = fresh_folder("outputs");
    {
        ShowProcess show(dir, "--osc " + r.target());
        ASSERT_TRUE(show.show()["armed"].get<bool>());
        // The squats of the looping replay (4 times real time) reach the receiver.
        ASSERT_TRUE(eventually([&] { return r.count("/kinedex/trigger") >= 1; }, 15s)) << show.err();
        EXPECT_EQ(r.got().front().second, "squat");
        // Disarmed, nothing: neither the stream's cues nor the test button.
        ASSERT_EQ(show.post("/api/show/arm", {{"armed", false}}).first, 200);
        std::this_thread::sleep_for(100ms);
        const std::size_t before = r.got().size();
        const auto [status, body] = show.post("/api/show/fire", {{"name", "squat"}});
        EXPECT_EQ(status, 400);
        EXPECT_NE(body["error"].get<std::string>().find("disarmed"), std::string::npos);
        std::this_thread::sleep_for(4s);  // a whole pass of the replay
        EXPECT_EQ(r.got().size(), before);
        EXPECT_GT(show.show()["withheld"].get<int>(), 0);
        // A cue of its own, fired by hand.
        ASSERT_EQ(show.post("/api/show/pattern", {{"name", "squat"}, {"osc", {{"address", "/go/squat"}}}}).first, 200);
        show.kill9();
    }
    // Killed disarmed, it starts disarmed, the cue kept.
    ShowProcess again(dir, "--osc " + r.target());
    const json s = again.show();
    EXPECT_FALSE(s["armed"].get<bool>());
    ASSERT_NE(pattern_in(s, "squat"), nullptr);
    EXPECT_EQ((*pattern_in(s, "squat"))["osc"]["address"], "/go/squat");
    ASSERT_EQ(again.post("/api/show/arm", {{"armed", true}}).first, 200);
    ASSERT_EQ(again.post("/api/show/fire", {{"name", "squat"}}).first, 200);
    EXPECT_TRUE(eventually([&] { return r.count("/go/squat") >= 1; }));
    // A pattern off sends nothing of its own.
    ASSERT_EQ(again.post("/api/show/pattern", {{"name", "squat"}, {"enabled", false}}).first, 200);
    std::this_thread::sleep_for(100ms);
    const std::size_t before = r.count("/go/squat");
    std::this_thread::sleep_for(4s);
    EXPECT_EQ(r.count("/go/squat"), before);
}

void send_control(int port, const char* path, const char* label = nullptr) {
    lo_address a = lo_address_new("127.0.0.1", std::to_string(port).c_str());
    if (label)
        lo_send(a, path, "s", label);
    else
        lo_send(a, path, "");
    lo_address_free(a);
}

TEST(ShowCli, OscControlInArmsSwitchesAndRecords) {
    ShowProcess show(fresh_folder("control"));
    send_control(show.control_port(), "/kinedex/disarm");
    EXPECT_TRUE(eventually([&] { return !show.show()["armed"].get<bool>(); }));
    send_control(show.control_port(), "/kinedex/pattern/off", "squat");
    EXPECT_TRUE(eventually([&] { return !(*pattern_in(show.show(), "squat"))["enabled"].get<bool>(); }));
    send_control(show.control_port(), "/kinedex/arm");
    EXPECT_TRUE(eventually([&] { return show.show()["armed"].get<bool>(); }));
    send_control(show.control_port(), "/kinedex/record/start");
    EXPECT_TRUE(eventually([&] { return show.get("/api/state")["live"]["recording"].get<bool>(); }));
    std::this_thread::sleep_for(600ms);
    send_control(show.control_port(), "/kinedex/record/stop", "kick");
    EXPECT_TRUE(eventually([&] { return show.get("/api/show/takes")["takes"].size() == 1; }));
    EXPECT_EQ(show.get("/api/show/takes")["takes"][0]["label"], "kick");
    // One it cannot obey is said so, and changes nothing.
    send_control(show.control_port(), "/kinedex/explode");
    send_control(show.control_port(), "/kinedex/pattern/on");  // no name
    EXPECT_TRUE(eventually([&] { return show.err().find("no control /kinedex/explode") != std::string::npos; }));
    EXPECT_TRUE(eventually([&] { return show.err().find("takes one string") != std::string::npos; }));
    EXPECT_FALSE((*pattern_in(show.show(), "squat"))["enabled"].get<bool>());
    // A datagram past kMaxControlBytes is refused whole, however it starts.
    std::string big = "/kinedex/arm";
    big.resize(5000, '\0');
    const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<std::uint16_t>(show.control_port()));
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::sendto(fd, big.data(), big.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to),
              static_cast<ssize_t>(big.size()));
    ::close(fd);
    EXPECT_TRUE(eventually([&] { return show.err().find("longer than 4096 bytes") != std::string::npos; }));
}

TEST(ShowCli, TakesAreKeptOneRecordingAtATimeAndLearnedFrom) {
    const fs::path dir = fresh_folder("takes", false);
    {
        ShowProcess show(dir);
        ASSERT_TRUE(eventually([&] { return show.get("/api/state")["live"]["fps"].get<double>() > 0; }));
        const auto take = [&](const std::string& label) {
            EXPECT_EQ(show.post("/api/record/start", json::object()).first, 200);
            // A second Record (another tab) is refused; the take goes on.
            const auto [status, body] = show.post("/api/record/start", json::object());
            EXPECT_EQ(status, 400);
            EXPECT_NE(body["error"].get<std::string>().find("under way already"), std::string::npos);
            std::this_thread::sleep_for(700ms);
            // A label refused keeps the take under way.
            EXPECT_EQ(show.post("/api/record/stop", {{"label", "big jump #1"}}).first, 400);
            EXPECT_TRUE(show.get("/api/state")["live"]["recording"].get<bool>());
            const auto [s, b] = show.post("/api/record/stop", {{"label", label}});
            EXPECT_EQ(s, 200) << b;
            return b["take"].get<std::string>();
        };
        EXPECT_EQ(take(""), "take-0001");  // kept unlabelled
        take("a");
        take("a");
        take("b");
        json takes = show.get("/api/show/takes")["takes"];
        ASSERT_EQ(takes.size(), 4u);
        EXPECT_EQ(takes[0]["label"], "");
        EXPECT_TRUE(fs::exists(dir / "takes" / "take-0001.bvh"));
        // Labelled later, one deleted.
        EXPECT_EQ(show.post("/api/show/take", {{"id", "take-0001"}, {"label", "a"}}).first, 200);
        EXPECT_EQ(show.post("/api/show/take/delete", {{"id", "take-0004"}}).first, 200);
        EXPECT_FALSE(fs::exists(dir / "takes" / "take-0004.bvh"));
        EXPECT_EQ(show.post("/api/show/take/delete", {{"id", "../show"}}).first, 400);
        const auto [s, learned] = show.post("/api/learn", {{"label", "a"}});
        ASSERT_EQ(s, 200) << learned;
        EXPECT_EQ(learned["examples"], 3);
        EXPECT_EQ(learned["negatives"], 0);
        EXPECT_TRUE(fs::exists(dir / "patterns" / "a.json"));
    }
    // Started again: the same takes, the pattern live.
    ShowProcess again(dir);
    const json takes = again.get("/api/show/takes")["takes"];
    ASSERT_EQ(takes.size(), 3u);
    EXPECT_EQ(takes[0]["label"], "a");
    ASSERT_NE(pattern_in(again.show(), "a"), nullptr);
    EXPECT_TRUE((*pattern_in(again.show(), "a"))["loaded"].get<bool>());
}

TEST(ShowCli, KilledDuringWritesItStartsAgainAsItWas) {
    const fs::path dir = fresh_folder("killed");
    std::mt19937 rng(7);
    const double values[] = {0.5, 0.75, 1.25, 1.5, 2.0, 3.0};
    for (int round = 0; round < 4; ++round) {
        std::atomic<int> acked{-1};
        {
            ShowProcess show(dir);
            std::atomic<bool> stop{false};
            std::thread writer([&] {
                for (int i = 0; !stop; ++i) {
                    const json change = {{"name", "squat"}, {"sensitivity", values[i % 6]}, {"enabled", i % 2 == 0}};
                    if (show.post("/api/show/pattern", change).first == 200) acked = i;
                }
            });
            std::this_thread::sleep_for(std::chrono::milliseconds(100 + rng() % 300));
            show.kill9();  // mid-write, as likely as not
            stop = true;
            writer.join();
        }
        ASSERT_GE(acked.load(), 0);
        const Show on_disk = show_from_json("show.json", read_file((dir / "show.json").string()));
        ShowProcess again(dir);
        const json s = again.show();
        const json* squat = pattern_in(s, "squat");
        ASSERT_NE(squat, nullptr);
        // The last change answered, or the one under way when killed.
        const int a = acked.load();
        const double got = (*squat)["sensitivity"].get<double>();
        EXPECT_TRUE(got == values[a % 6] || got == values[(a + 1) % 6]) << got << " after " << a;
        EXPECT_EQ(got, on_disk.patterns.at("squat").sensitivity);
        EXPECT_EQ((*squat)["enabled"].get<bool>(), on_disk.patterns.at("squat").enabled);
    }
}

// The slider's value multiplies the threshold in the running stream: four times the
// learned one fires on more of the performer's moves than a quarter of it, over the same
// passes of the replay, without learning again.
TEST(ShowCli, SensitivityChangesTheRunningThreshold) {
    Receiver r;
    ShowProcess show(fresh_folder("sensitivity"), "--osc " + r.target());
    const auto count_over_a_pass = [&](double sensitivity) {
        EXPECT_EQ(show.post("/api/show/pattern", {{"name", "squat"}, {"sensitivity", sensitivity}}).first, 200);
        std::this_thread::sleep_for(100ms);
        const std::size_t before = r.count("/kinedex/trigger");
        std::this_thread::sleep_for(6100ms);  // two passes of the 12 s performer at 4 times real time
        return r.count("/kinedex/trigger") - before;
    };
    const std::size_t strict = count_over_a_pass(0.25), loose = count_over_a_pass(4);
    EXPECT_GT(loose, strict) << "at 0.25: " << strict << ", at 4: " << loose;
    EXPECT_EQ((*pattern_in(show.show(), "squat"))["sensitivity"], 4.0);
}

TEST(ShowCli, ADamagedShowFileIsRefusedByFieldAndKept) {
    const fs::path dir = fresh_folder("damaged");
    const std::string text = "{\"format\": \"kinedex-show\", \"version\": 1, \"outputs\": {\"osc\": [3]}}";
    std::ofstream(dir / "show.json") << text;
    ShowProcess show(dir, "", false);
    EXPECT_NE(show.wait(), 0);
    EXPECT_NE(show.err().find("'outputs.osc[0]'"), std::string::npos) << show.err();
    EXPECT_EQ(slurp(dir / "show.json"), text);
    EXPECT_TRUE(fs::exists(dir / "patterns" / "squat.json"));
}

}  // namespace
}  // namespace kinedex::test
