// kinedex serve's answers: every request but the event stream, as a function of the
// request (HttpRequest to HttpReply, no sockets), so that the fuzz harness calls it as
// the server does. The rules (cli/http_guard.hpp) are applied first; then
//   GET  /api/state                           the live session's and the library's state
//   POST /api/record/start   {}               start recording an example from the stream
//   POST /api/record/stop    {"label": NAME}  keep it as an example of NAME
//   POST /api/learn          {"label": NAME}  learn NAME from its examples, live at once
//   GET  /api/pattern?name=NAME               a pattern as its file
//   GET  /api/query?clip=FILE@S:E&set=&mode=&features=     a query by example
//   GET  /api/search?pattern=FILE[&pattern=FILE...]        a pattern search
//   GET  /api/poses?motion=ID&start=&end=&step=            a motion's poses
//   GET  anything else                        a file of the pages (--web)
// Files a client names (clips, patterns) are read only inside the folders of the index,
// its motions and the --patterns files.
#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli/http_guard.hpp"

namespace kinedex::cli {

class LiveSession;
class LibraryService;

inline constexpr std::size_t kMaxSearchPatterns = 16;  // pattern files in one search

class ServeApi {
public:
    // `live` and `library` may be null (serve without a stream, or without an index).
    ServeApi(const HttpGuard& guard, std::filesystem::path pages, LiveSession* live, LibraryService* library);
    HttpReply respond(const HttpRequest& req) const;
    nlohmann::json state() const;

private:
    HttpReply route(const HttpRequest& req) const;
    HttpReply page(const std::string& path) const;
    LiveSession& need_live() const;
    LibraryService& need_library() const;

    const HttpGuard& guard_;
    AllowedFolders pages_;
    LiveSession* live_;
    LibraryService* library_;
};

}  // namespace kinedex::cli
