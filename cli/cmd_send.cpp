// kinedex send --to vmc:HOST:PORT|xsens:HOST:PORT|rokoko:HOST:PORT|natnet:[HOST:PORT]|axis:[HOST:]PORT|
//              axis+udp:HOST:PORT FILE [--speed F|max]
//              [--loop] [--jitter-ms J] [--drop P] [--reorder P] [--seed N] [--loose] [--no-clock]
//              [--axis-format binary|string] [--character ID] [--split N] [--truncate P] [--actor NAME] [--json]
//              [--natnet-version 3.0|3.1|4.0|4.1] [--natnet-coordinates local|global] [--natnet-multicast ADDR]
//              [--natnet-late-from SECONDS]
// Plays a motion file as a tracker would send it: for checking a set-up, and for tests.
#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/interrupt.hpp"
#include "cli/options.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/core/offline/text.hpp"
#include "kinedex/drivers/net.hpp"
#include "kinedex/sim/axis_broadcaster.hpp"
#include "kinedex/sim/natnet_performer.hpp"
#include "kinedex/sim/rokoko_performer.hpp"
#include "kinedex/sim/vmc_performer.hpp"
#include "kinedex/sim/xsens_performer.hpp"
#include "kinedex/stream/frame.hpp"

namespace kinedex::cli {
namespace {

struct SendArgs {
    std::string to, file, speed = "1", axis_format = "binary", actor = "Performer";
    std::vector<std::string> with;  // other performers' motion files, in the same stream
    bool loop = false, loose = false, no_clock = false, json = false;
    double jitter_ms = 0, drop = 0, reorder = 0, truncate = 0;
    double natnet_late_from_s = 0;  // natnet: --with's performers walk in this far into the stream
    int character = 0, split = sim::kMvnSegments;
    std::string natnet_version = "4.1", natnet_coordinates = "local", natnet_multicast;
    std::uint64_t seed = 1;
    MotionOptions motion;
};

// One play of `send`: the motion files read, the target, what the sender counts.
struct Send {
    const SendArgs& a;
    double speed;
    drivers::HostPort target;
    LoadOptions lo;
    std::vector<Motion> motions;  // the file's, then --with's
    std::stop_token stop;
    nlohmann::json& summary;

    sim::VmcPerformer vmc(const Motion& motion) const {
        const RigMap rig = map_rig(motion.skeleton, motion.path);
        return sim::VmcPerformer(motion, rig, is_z_up(motion, rig, lo.up));
    }
    // Every motion as a performer of the sender's kind, made from its VMC performer.
    template <class Performer, class... Extra>
    std::vector<Performer> performers(const Extra&... extra) const {
        std::vector<Performer> out;
        for (const Motion& motion : motions) out.emplace_back(vmc(motion), extra...);
        return out;
    }
    // The options every network sender shares, from the command's.
    template <class Options>
    Options network_options() const {
        Options o;
        o.speed = speed;
        o.loop = a.loop;
        o.drop = a.drop;
        o.reorder = a.reorder;
        o.truncate = a.truncate;
        o.seed = a.seed;
        return o;
    }
    void count(const sim::NetworkSendCounters& c) const {
        summary.update(
            {{"frames", c.frames}, {"dropped", c.dropped}, {"reordered", c.reordered}, {"truncated", c.truncated}});
    }
};

template <class Performer>
std::vector<const Performer*> pointers(const std::vector<Performer>& performers) {
    std::vector<const Performer*> out;
    for (const Performer& p : performers) out.push_back(&p);
    return out;
}

void send_vmc(const Send& s) {
    const SendArgs& a = s.a;
    sim::SendOptions o;
    o.speed = s.speed;
    o.loop = a.loop;
    o.jitter_ms = a.jitter_ms;
    o.drop = a.drop;
    o.reorder = a.reorder;
    o.loose = a.loose;
    o.send_time = !a.no_clock;
    o.seed = a.seed;
    const sim::SendCounters c = sim::send_vmc(s.vmc(s.motions.front()), s.target.host, s.target.port, o, s.stop);
    s.summary.update({{"frames", c.frames}, {"dropped", c.dropped}, {"reordered", c.reordered}});
}

void send_xsens(const Send& s) {
    auto o = s.network_options<sim::XsensSendOptions>();
    o.per_datagram = s.a.split;
    o.character = s.a.character;
    const auto performers = s.performers<sim::XsensPerformer>();
    const sim::XsensSendCounters c = sim::send_xsens(pointers(performers), s.target.host, s.target.port, o, s.stop);
    s.count(c);
    s.summary["datagrams"] = c.datagrams;
}

void send_rokoko(const Send& s) {
    auto o = s.network_options<sim::RokokoSendOptions>();
    o.actor = s.a.actor;
    const auto performers = s.performers<sim::RokokoPerformer>();
    const sim::RokokoSendCounters c = sim::send_rokoko(pointers(performers), s.target.host, s.target.port, o, s.stop);
    s.count(c);
    s.summary["largest_datagram"] = c.largest_datagram;
}

// Motive's command port served here (1510 unless the URI says); frames to every client.
void serve_natnet(const Send& s) {
    const SendArgs& a = s.a;
    auto o = s.network_options<sim::NatNetSendOptions>();
    o.layout.major = a.natnet_version[0] - '0';
    o.layout.minor = a.natnet_version[2] - '0';
    o.multicast = a.natnet_multicast;
    const auto performers = s.performers<sim::NatNetPerformer>(a.natnet_coordinates == "local");
    o.late_from = static_cast<int>(std::lround(a.natnet_late_from_s * performers.front().fps()));
    const sim::NatNetSendCounters c =
        sim::serve_natnet(pointers(performers), s.target.host, s.target.port, o, s.stop, [&](int bound) {
            std::fprintf(stderr, "kinedex: serving NatNet %s as Motive does on %s:%d (UDP command port)\n",
                         a.natnet_version.c_str(), s.target.host.c_str(), bound);
        });
    s.count(c);
    s.summary["clients"] = c.clients;
}

void send_axis(const Send& s, bool tcp) {
    const SendArgs& a = s.a;
    const Motion& m = s.motions.front();
    if (m.skeleton.nodes.empty() || m.skeleton.nodes[0].bone_end)
        throw InputError(a.file + ": an Axis broadcast carries a BVH file's channels; give a .bvh file");
    sim::AxisSendOptions o;
    o.speed = s.speed;
    o.loop = a.loop;
    o.drop = a.drop;
    o.seed = a.seed;
    o.format = a.axis_format == "string" ? sim::AxisFormat::string : sim::AxisFormat::binary;
    if (tcp)
        s.summary["frames"] = sim::serve_axis_tcp(m, s.target.host, s.target.port, o, s.stop, [&](int port) {
            std::fprintf(stderr, "kinedex: serving the Axis BVH broadcast on %s:%d (TCP)\n", s.target.host.c_str(),
                         port);
        });
    else
        s.summary["frames"] = sim::send_axis_udp(m, s.target.host, s.target.port, o, s.stop);
}

// The senders by scheme: the form of --to, whether --with's other performers go in the
// same stream, and the sender.
struct Sender {
    const char* scheme;
    const char* form;
    bool several;
    void (*send)(const Send&);
};
const Sender kSenders[] = {
    {"vmc", "vmc:HOST:PORT", false, send_vmc},
    {"xsens", "xsens:HOST:PORT", true, send_xsens},
    {"rokoko", "rokoko:HOST:PORT", true, send_rokoko},
    {"natnet", "natnet:[HOST:PORT]", true, serve_natnet},
    {"axis", "axis:[HOST:]PORT", false, [](const Send& s) { send_axis(s, true); }},
    {"axis+udp", "axis+udp:HOST:PORT", false, [](const Send& s) { send_axis(s, false); }},
};

// The sender of `scheme`; nullptr for none.
const Sender* find_sender(const std::string& scheme) {
    for (const Sender& s : kSenders)
        if (scheme == s.scheme) return &s;
    return nullptr;
}

[[noreturn]] void unknown_scheme(const SendArgs& a) {
    std::string forms;
    for (std::size_t i = 0; i < std::size(kSenders); ++i)
        forms += (i == 0 ? "" : i + 1 == std::size(kSenders) ? " or " : ", ") + std::string(kSenders[i].form);
    throw InputError("--to '" + a.to + "': expected " + forms);
}

int run_send(const SendArgs& a) {
    const double speed = parse_speed(a.speed);
    const auto colon = a.to.find(':');
    const std::string scheme = a.to.substr(0, colon), where = colon == std::string::npos ? "" : a.to.substr(colon + 1);
    drivers::HostPort target;
    try {
        target = scheme == "natnet" && where.empty()
                     ? drivers::HostPort{"127.0.0.1", 1510}
                     : drivers::parse_host_port(where, "127.0.0.1", "--to " + scheme + ":");
    } catch (const Error& e) {
        throw InputError(e.what());
    }
    const LoadOptions lo = a.motion.load();
    std::vector<Motion> motions;
    motions.push_back(read_motion(a.file, lo));
    const Sender* sender = find_sender(scheme);
    if (!a.with.empty() && (sender == nullptr || !sender->several))
        throw UsageError("--with: several performers in one stream are sent as xsens, rokoko or natnet, not " + scheme);
    if (a.with.size() + 1 > static_cast<std::size_t>(stream::kMaxPerformers))
        throw UsageError(fmt::format("--with: {} performers; a stream takes at most {}", a.with.size() + 1,
                                     stream::kMaxPerformers));
    // Several performers: each one's motion read as the first one's.
    for (const std::string& path : a.with) motions.push_back(read_motion(path, lo));
    Interrupt interrupt;
    nlohmann::json summary = {{"to", a.to}, {"file", a.file}};
    try {
        if (sender == nullptr) unknown_scheme(a);
        sender->send(Send{a, speed, target, lo, std::move(motions), interrupt.token(), summary});
    } catch (const InputError&) {
        throw;
    } catch (const Error& e) {  // the address cannot be resolved, bound or reached
        throw InputError("--to " + a.to + ": " + e.what());
    }
    print_all(a.json
                  ? summary.dump() + "\n"
                  : fmt::format("sent {} frames of {} to {}{}\n", summary["frames"].get<std::int64_t>(), a.file, a.to,
                                summary.contains("dropped") ? fmt::format(" ({} dropped, {} reordered on purpose)",
                                                                          summary["dropped"].get<std::int64_t>(),
                                                                          summary["reordered"].get<std::int64_t>())
                                                            : std::string()));
    return 0;
}

}  // namespace

Command add_send_command(CLI::App& app) {
    auto a = std::make_shared<SendArgs>();
    CLI::App* cmd = app.add_subcommand(
        "send", "Play a motion file as a VMC performer, Xsens MVN's network streamer or an Axis BVH broadcast");
    cmd->add_option(
           "--to", a->to,
           "vmc:HOST:PORT (OSC bundles over UDP, Unity's axes and HumanBodyBones names), xsens:HOST:PORT (MVN's "
           "pose as quaternions, MXTP02 over UDP, 23 segments; MVN's port is 9763), rokoko:HOST:PORT (Rokoko "
           "Studio's JSON v3 over UDP; Studio's port is 14043), axis:[HOST:]PORT "
           "(serve an Axis BVH broadcast over TCP; loopback unless HOST says otherwise), natnet:[HOST:PORT] (serve "
           "OptiTrack Motive's NatNet on the UDP command port, 127.0.0.1:1510 by default: answers connect and model "
           "requests, frames to each client), or "
           "axis+udp:HOST:PORT")
        ->required();
    cmd->add_option("FILE", a->file, "Motion file (BVH or ASF/AMC; a BVH file for axis)")->required();
    cmd->add_option("--with", a->with,
                    "xsens, rokoko, natnet: another performer's motion file in the same stream (repeatable; as MVN's "
                    "next character ids, Studio's actors NAME2, NAME3..., Motive's skeletons); the frames at the first "
                    "file's rate, until the longest ends")
        ->allow_extra_args(false);
    cmd->add_option("--speed", a->speed, "Pacing: the recording's rate times FACTOR (1 = real time), or max");
    cmd->add_flag("--loop", a->loop, "Start again at the end, until Ctrl-C");
    cmd->add_option("--jitter-ms", a->jitter_ms, "VMC: send each frame up to J ms late (uniformly)")
        ->check(CLI::Range(0.0, 10000.0));
    cmd->add_option("--drop", a->drop, "Probability a frame is not sent")->check(CLI::Range(0.0, 1.0));
    cmd->add_option("--reorder", a->reorder,
                    "VMC, xsens, rokoko, natnet: probability a frame is held back and sent after the next")
        ->check(CLI::Range(0.0, 1.0));
    cmd->add_option("--seed", a->seed, "Seed of the faults");
    cmd->add_flag("--loose", a->loose, "VMC: every message its own packet (senders that do not bundle)");
    cmd->add_flag("--no-clock", a->no_clock, "VMC: no /VMC/Ext/T (senders that send no clock)");
    cmd->add_option("--axis-format", a->axis_format, "Axis: binary (default) or string")
        ->check(CLI::IsMember({"binary", "string"}));
    cmd->add_option("--character", a->character, "xsens: MVN's character id (0 for the first character)")
        ->check(CLI::Range(0, 255));
    cmd->add_option("--split", a->split, "xsens: at most N segments a datagram (a pose split, the last flagged)")
        ->check(CLI::Range(1, sim::kMvnSegments));
    cmd->add_option("--truncate", a->truncate, "xsens, rokoko, natnet: probability a datagram is cut short")
        ->check(CLI::Range(0.0, 1.0));
    cmd->add_option("--actor", a->actor, "rokoko: the actor's name (default Performer)");
    cmd->add_option("--natnet-version", a->natnet_version, "natnet: the NatNet layout sent (default 4.1)")
        ->check(CLI::IsMember({"3.0", "3.1", "4.0", "4.1"}));
    cmd->add_option("--natnet-coordinates", a->natnet_coordinates,
                    "natnet: bones local to their parents (Motive's \"Local Rigid Bodies\", default) or global")
        ->check(CLI::IsMember({"local", "global"}));
    cmd->add_option("--natnet-late-from", a->natnet_late_from_s,
                    "natnet: --with's performers walk in this many seconds into the stream (Motive describes and "
                    "streams them from then on, the frame flagged \"models changed\"; default 0: from the start)")
        ->check(CLI::Range(0.0, 86400.0));
    cmd->add_option("--natnet-multicast", a->natnet_multicast,
                    "natnet: frames to this multicast group's port 1511 (Motive's Multicast type), not to each client");
    cmd->add_flag("--json", a->json, "Print one JSON object when done");
    add_motion_options(*cmd, a->motion);
    return {cmd, [a] { return run_send(*a); }};
}

}  // namespace kinedex::cli
