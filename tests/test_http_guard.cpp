// The web server's rules (cli/http_guard.hpp) and its answers (cli/serve_api.hpp) called
// directly, as the fuzz harness does: who is obeyed, what is refused and how (a JSON
// error), and the pattern reader's limits. tests/web/test_web.py (case hostile) sends the
// same over sockets to a running kinedex serve.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli/http_guard.hpp"
#include "cli/serve_api.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/pattern_json.hpp"

namespace kinedex::test {
namespace {

namespace fs = std::filesystem;
using cli::Access;
using cli::HttpRequest;

const std::string kToken = "0123456789abcdef0123456789abcdef";

cli::HttpGuard guard() {
    return cli::HttpGuard({"127.0.0.1:8080", "localhost:8080"}, kToken);
}

HttpRequest get(const std::string& path) {
    HttpRequest r;
    r.method = "GET";
    r.path = path;
    r.headers.emplace("host", "127.0.0.1:8080");
    r.headers.emplace("x-kinedex-token", kToken);
    return r;
}

HttpRequest post(const std::string& path, const std::string& body) {
    HttpRequest r = get(path);
    r.method = "POST";
    r.body = body;
    r.headers.emplace("origin", "http://127.0.0.1:8080");
    r.headers.emplace("content-type", "application/json");
    r.headers.emplace("content-length", std::to_string(body.size()));
    return r;
}

HttpRequest without(HttpRequest r, const std::string& header) {
    r.headers.erase(header);
    return r;
}

HttpRequest with(HttpRequest r, const std::string& header, const std::string& value) {
    r.headers.erase(header);
    r.headers.emplace(header, value);
    return r;
}

int status_of(const HttpRequest& r) {
    const auto refusal = guard().refuse(r, cli::access_of(r));
    return refusal ? refusal->status : 200;
}

TEST(HttpGuard, NamesFollowTheirStatedRule) {
    EXPECT_TRUE(cli::is_valid_name("kick_left.2-b"));
    EXPECT_TRUE(cli::is_valid_name(std::string(64, 'a')));
    EXPECT_FALSE(cli::is_valid_name(""));
    EXPECT_FALSE(cli::is_valid_name(std::string(65, 'a')));
    for (const char* bad : {"\xFF", "a b", "a/b", "..\\x", "caf\xC3\xA9", "a\nb", "<script>"})
        EXPECT_FALSE(cli::is_valid_name(bad)) << bad;
}

TEST(HttpGuard, Utf8IsCheckedStrictly) {
    EXPECT_TRUE(cli::is_valid_utf8("caf\xC3\xA9 \xF0\x9F\x98\x80"));
    for (const char* bad : {"\xFF", "\xC0\xAF", "\xED\xA0\x80", "\xF4\x90\x80\x80", "\xE2\x82"})
        EXPECT_FALSE(cli::is_valid_utf8(bad)) << bad;
    EXPECT_FALSE(cli::is_clean_text(std::string("a\0b", 3)));
    EXPECT_FALSE(cli::is_clean_text("a\x7F"));
}

TEST(HttpGuard, JsonTextNeverThrowsOnBytesThatAreNotUtf8) {
    // Finding 1: the label %FF in an event aborted the server.
    const nlohmann::json j = {{"label", "\xFF\xFE"}};
    EXPECT_THROW((void)j.dump(), nlohmann::json::type_error);
    std::string text;
    ASSERT_NO_THROW(text = cli::json_text(j));
    EXPECT_EQ(nlohmann::json::parse(text)["label"], "\xEF\xBF\xBD\xEF\xBF\xBD");
}

TEST(HttpGuard, HostMustBeAnAddressTheServerPrinted) {
    EXPECT_EQ(status_of(get("/api/state")), 200);
    EXPECT_EQ(status_of(with(get("/api/state"), "host", "localhost:8080")), 200);
    EXPECT_EQ(status_of(with(get("/api/state"), "host", "evil.example")), 403);  // DNS rebinding
    EXPECT_EQ(status_of(with(get("/live.html"), "host", "evil.example:8080")), 403);
    EXPECT_EQ(status_of(without(get("/live.html"), "host")), 403);
    EXPECT_EQ(status_of(without(get("/live.html"), "x-kinedex-token")), 200);  // a page needs no token
}

TEST(HttpGuard, AnotherSitesPageIsRefused) {
    EXPECT_EQ(status_of(with(post("/api/record/start", "{}"), "origin", "http://evil.example")), 403);
    EXPECT_EQ(status_of(with(post("/api/record/start", "{}"), "origin", "null")), 403);
    EXPECT_EQ(status_of(with(get("/api/events"), "origin", "http://127.0.0.1:9999")), 403);
    EXPECT_EQ(status_of(post("/api/record/start", "{}")), 200);
}

TEST(HttpGuard, TheApiNeedsTheRunsToken) {
    EXPECT_EQ(status_of(without(get("/api/state"), "x-kinedex-token")), 403);
    EXPECT_EQ(status_of(with(get("/api/state"), "x-kinedex-token", std::string(32, '0'))), 403);
    HttpRequest in_query = without(get("/api/events"), "x-kinedex-token");
    in_query.params.emplace("token", kToken);
    EXPECT_EQ(status_of(in_query), 200);  // an EventSource cannot set headers
    HttpRequest change = without(post("/api/learn", R"({"label":"a"})"), "x-kinedex-token");
    change.params.emplace("token", kToken);
    EXPECT_EQ(status_of(change), 403);  // a change carries it in its header
    EXPECT_EQ(status_of(without(post("/api/learn", "{}"), "x-kinedex-token")), 403);
}

TEST(HttpGuard, AChangeIsAPostOfAJsonObjectOnly) {
    EXPECT_EQ(status_of(with(post("/api/learn", "label=x"), "content-type", "application/x-www-form-urlencoded")), 415);
    EXPECT_EQ(status_of(with(post("/api/learn", "{}"), "content-type", "text/plain")), 415);
    HttpRequest query = post("/api/record/stop", "{}");
    query.params.emplace("label", "x");
    EXPECT_EQ(status_of(query), 400);
    EXPECT_EQ(status_of(without(post("/api/learn", "{}"), "content-length")), 411);
    EXPECT_EQ(status_of(with(post("/api/learn", "{}"), "transfer-encoding", "chunked")), 411);
    EXPECT_EQ(status_of(with(post("/api/learn", "{}"), "content-length", "-5")), 400);
    EXPECT_EQ(status_of(with(post("/api/learn", "{}"), "content-length", "100000000")), 413);
    EXPECT_EQ(status_of(post("/api/learn", "[1]")), 400);
    EXPECT_EQ(status_of(post("/api/learn", "{\"label\": \"\xFF\"}")), 400);
    EXPECT_EQ(status_of(post("/api/learn", std::string(cli::kMaxBodyBytes + 1, ' '))), 413);
}

TEST(HttpGuard, PathsAndParametersAreCleanText) {
    EXPECT_EQ(status_of(get(std::string("/live.html\0.js", 14))), 400);
    HttpRequest bad = get("/api/pattern");
    bad.params.emplace("name", "\xFF");
    EXPECT_EQ(status_of(bad), 400);
    HttpRequest padded = get("/live.html");
    for (int i = 0; i < 20; ++i) padded.headers.emplace("x-pad-" + std::to_string(i), std::string(1000, 'a'));
    EXPECT_EQ(status_of(padded), 431);
    HttpRequest long_one = get("/api/query");
    long_one.params.emplace("clip", std::string(cli::kMaxParamBytes + 1, 'a'));
    EXPECT_EQ(status_of(long_one), 400);
}

TEST(HttpGuard, TokensAreFreshAndLong) {
    const std::string a = cli::new_token(), b = cli::new_token();
    EXPECT_EQ(a.size(), 32u);
    EXPECT_NE(a, b);
}

class ServeApiTest : public ::testing::Test {
protected:
    void SetUp() override {
        root = fs::temp_directory_path() / ("kinedex_http_guard_" + std::to_string(::getpid()));
        fs::remove_all(root);
        pages = root / "web";
        fs::create_directories(pages);
        std::ofstream(pages / "index.html") << "<p>kinedex</p>";
        std::ofstream(root / "secret.txt") << "secret";
        fs::create_symlink(root / "secret.txt", pages / "out.html");
    }
    void TearDown() override { fs::remove_all(root); }
    cli::HttpGuard rules = guard();
    fs::path root, pages;
};

TEST_F(ServeApiTest, EveryAnswerIsJsonAndEveryRefusalAnError) {
    const cli::ServeApi api(rules, pages, nullptr, nullptr);
    const std::vector<HttpRequest> requests = {get("/api/state"),
                                               get("/api/nothing"),
                                               post("/api/record/start", "{}"),
                                               post("/api/record/stop", R"({"label":"\u00ff"})"),
                                               post("/api/learn", "{}"),
                                               with(get("/api/state"), "host", "evil:1")};
    const std::vector<int> expected = {200, 404, 400, 400, 400, 403};
    for (std::size_t i = 0; i < requests.size(); ++i) {
        const cli::HttpReply reply = api.respond(requests[i]);
        EXPECT_EQ(reply.status, expected[i]) << requests[i].path << ": " << reply.body;
        EXPECT_EQ(reply.content_type, "application/json");
        const nlohmann::json j = nlohmann::json::parse(reply.body);
        if (reply.status != 200) {
            EXPECT_TRUE(j.at("error").is_string()) << reply.body;
        }
    }
    EXPECT_NE(api.respond(post("/api/record/stop", R"({"label":"\u00ff"})")).body.find("A-Z a-z 0-9"),
              std::string::npos);
}

TEST_F(ServeApiTest, PagesComeOnlyFromInsideTheirFolder) {
    const cli::ServeApi api(rules, pages, nullptr, nullptr);
    EXPECT_EQ(api.respond(get("/")).body, "<p>kinedex</p>");
    EXPECT_EQ(api.respond(get("/index.html")).content_type, "text/html; charset=utf-8");
    for (const char* path : {"/out.html", "/../secret.txt", "/%2e%2e/secret.txt", "/missing.html", "/"}) {
        if (std::string(path) == "/") continue;
        const cli::HttpReply r = api.respond(get(path));
        EXPECT_EQ(r.status, 404) << path;
        EXPECT_EQ(r.body.find("secret\""), std::string::npos);
    }
}

TEST_F(ServeApiTest, FoldersRefuseEverythingOutsideThemAlike) {
    const cli::AllowedFolders folders({pages});
    std::string missing, outside;
    try {
        folders.resolve("/etc/nonexistent-kinedex", "refused");
    } catch (const InputError& e) {
        missing = e.what();
    }
    try {
        folders.resolve("/etc/passwd", "refused");
    } catch (const InputError& e) {
        outside = e.what();
    }
    EXPECT_EQ(missing, "refused");
    EXPECT_EQ(outside, missing);  // whether the file exists is not told
    EXPECT_THROW(folders.resolve((pages / "out.html").string(), "refused"), InputError);  // a link out
    EXPECT_THROW(folders.resolve(pages.string(), "refused"), InputError);                 // a folder
    EXPECT_EQ(folders.resolve((pages / "index.html").string(), "refused"), fs::canonical(pages / "index.html"));
}

// A pattern file of a valid template with `extra` fields.
std::string pattern_text(const std::string& extra, std::size_t columns = 3) {
    nlohmann::json j = {{"format", "kinedex-pattern"}, {"version", 1},     {"name", "p"},
                        {"kind", "motion_template"},   {"threshold", 0.1}, {"duration_s", {0.5, 1.0}}};
    j["template"] = nlohmann::json::array();
    for (std::size_t c = 0; c < columns; ++c) j["template"].push_back(std::vector<double>(31, 0.5));
    std::string text = j.dump();
    if (!extra.empty()) text = text.substr(0, text.size() - 1) + "," + extra + "}";
    return text;
}

TEST(PatternLimits, ALongTemplateIsRefusedNamingItsColumns) {
    EXPECT_NO_THROW(pattern_from_json("p.json", pattern_text("", kMaxTemplateColumns)));
    try {
        pattern_from_json("p.json", pattern_text("", kMaxTemplateColumns + 1));
        FAIL() << "accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("3001 columns"), std::string::npos) << e.what();
    }
    EXPECT_THROW(pattern_from_json("p.json", std::string(kMaxPatternFileBytes + 1, ' ')), InputError);
}

TEST(PatternLimits, AWrongOscFieldIsRefusedByTheOneReader) {
    EXPECT_NO_THROW(pattern_from_json("p.json", pattern_text(R"("osc": {"address": "/go", "args": [1, "a"]})")));
    for (const char* bad :
         {R"("osc": {"address": 5})", R"("osc": {"address": "go"})", R"("osc": [1])", R"("osc": {"args": [null]})",
          R"("osc": {"qlab": {"address": "x"}})", R"("osc": {"args": [4294967296]})"})
        EXPECT_THROW(pattern_from_json("p.json", pattern_text(bad)), InputError) << bad;
    const PatternFile f =
        pattern_file_from_json("p.json", pattern_text(R"("osc": {"address": "/a", "qlab": {"args": [true]}})"));
    ASSERT_TRUE(f.osc);
    EXPECT_EQ(f.osc->plain.address, "/a");
    ASSERT_TRUE(f.osc->named.at("qlab").args);
    EXPECT_EQ(std::get<bool>(f.osc->named.at("qlab").args->at(0)), true);
}

}  // namespace
}  // namespace kinedex::test
