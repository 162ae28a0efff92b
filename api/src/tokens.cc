// API tokens: creation, hashing, the first-start admin token and the /v1/tokens routes.
#include <fcntl.h>
#include <openssl/evp.h>
#include <openssl/rand.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "api/codec.h"
#include "routes.h"

namespace furrow::api {
namespace {

using nlohmann::json;

std::string Base64Url(const unsigned char* data, std::size_t size) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";
  std::string out;
  uint32_t buffer = 0;
  int bits = 0;
  for (std::size_t i = 0; i < size; ++i) {
    buffer = (buffer << 8) | data[i];
    bits += 8;
    while (bits >= 6) {
      bits -= 6;
      out += kAlphabet[(buffer >> bits) & 0x3f];
    }
  }
  if (bits > 0) out += kAlphabet[(buffer << (6 - bits)) & 0x3f];
  return out;
}

json TokenToJson(const storage::TokenRecord& token) {
  return {{"id", token.id},
          {"name", token.name},
          {"role", storage::RoleName(token.role)},
          {"created_at", IsoTime(token.created_unix_ms)}};
}

HttpResponse CreateTokenRoute(const ServiceContext& context, const RoutedRequest& request) {
  HttpResponse problem;
  std::optional<json> body = ReadJsonBody(request, {"application/json"}, &problem);
  if (!body) return problem;
  if (!body->is_object()) {
    return InvalidProblem({StatusCode::kInvalidArgument, "", "expected an object"}, request);
  }
  std::string name;
  std::optional<storage::Role> role;
  for (const auto& [key, value] : body->items()) {
    const std::string pointer = "/" + EscapePointerToken(key);
    if (key == "role") {
      if (value.is_string()) role = storage::ParseRole(value.get<std::string>());
      if (!role) {
        return InvalidProblem({StatusCode::kInvalidArgument, pointer,
                               "must be \"viewer\", \"operator\" or \"admin\""},
                              request);
      }
    } else if (key == "name") {
      if (!value.is_string() || value.get<std::string>().size() > kMaxFieldNameLength) {
        return InvalidProblem(
            {StatusCode::kInvalidArgument, pointer, "must be a string of at most 200 characters"},
            request);
      }
      name = value.get<std::string>();
    } else {
      return InvalidProblem({StatusCode::kInvalidArgument, pointer, "unknown member"}, request);
    }
  }
  if (!role) {
    return InvalidProblem({StatusCode::kInvalidArgument, "/role", "is required"}, request);
  }
  StatusOr<std::string> token = CreateToken(context.store(), *role, name);
  if (!token.ok()) return StoreProblem(token.status(), request);
  StatusOr<storage::TokenRecord> record = context.store().FindTokenByHash(Sha256Hex(*token));
  if (!record.ok()) return StoreProblem(record.status(), request);
  json out = TokenToJson(*record);
  out["token"] = *token;  // shown this once; only the hash is stored
  HttpResponse response = JsonResponse(201, out.dump());
  response.SetHeader("Location", "/v1/tokens/" + std::to_string(record->id));
  return response;
}

}  // namespace

std::string Sha256Hex(std::string_view text) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int size = 0;
  EVP_Digest(text.data(), text.size(), digest, &size, EVP_sha256(), nullptr);
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  for (unsigned int i = 0; i < size; ++i) {
    hex += kHex[digest[i] >> 4];
    hex += kHex[digest[i] & 0xf];
  }
  return hex;
}

StatusOr<std::string> RandomBase64Url(std::size_t bytes) {
  std::vector<unsigned char> secret(bytes);
  if (RAND_bytes(secret.data(), static_cast<int>(secret.size())) != 1) {
    return Status::Internal("the system's random generator failed");
  }
  return Base64Url(secret.data(), secret.size());
}

StatusOr<std::string> CreateToken(storage::Store& store, storage::Role role,
                                  const std::string& name) {
  StatusOr<std::string> secret = RandomBase64Url(32);
  if (!secret.ok()) return secret.status();
  std::string token = "fw_" + *secret;
  StatusOr<storage::TokenRecord> record = store.InsertToken(name, role, Sha256Hex(token));
  if (!record.ok()) return record.status();
  return token;
}

StatusOr<bool> EnsureAdminToken(storage::Store& store, const std::string& token_path) {
  StatusOr<int64_t> count = store.CountTokens();
  if (!count.ok()) return count.status();
  if (*count > 0) return false;
  StatusOr<std::string> token = CreateToken(store, storage::Role::kAdmin, "initial admin");
  if (!token.ok()) return token.status();
  // Written to a temporary file and renamed, so a reader never sees half a token. The file is
  // made afresh (a stale one, or a link planted in its place, is removed, never followed): with
  // O_EXCL and O_NOFOLLOW a link that reappears meanwhile makes the open fail instead.
  const std::string temporary = token_path + ".tmp";
  if (::unlink(temporary.c_str()) != 0 && errno != ENOENT) {
    return Status::Internal("cannot remove " + temporary + ": " + std::strerror(errno));
  }
  const int fd =
      ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) return Status::Internal("cannot write " + temporary + ": " + std::strerror(errno));
  const std::string line = *token + "\n";
  const bool written = ::fchmod(fd, 0600) == 0 &&
                       ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size()) &&
                       ::fsync(fd) == 0;
  ::close(fd);
  if (!written || ::rename(temporary.c_str(), token_path.c_str()) != 0) {
    return Status::Internal("cannot write " + token_path + ": " + std::strerror(errno));
  }
  return true;
}

void AddTokenRoutes(const ServiceContext& context, std::vector<Route>* routes) {
  using storage::Role;
  routes->push_back(
      {"POST",
       "/v1/tokens",
       Role::kAdmin,
       "Create an API token (the token is returned once)",
       {201, 400, 401, 403, 415, 422},
       "TokenRequest",
       "CreatedToken",
       {},
       [context](const RoutedRequest& request) { return CreateTokenRoute(context, request); }});
  routes->push_back({"GET",
                     "/v1/tokens",
                     Role::kAdmin,
                     "List API tokens (never the secrets)",
                     {200, 401, 403},
                     "",
                     "TokenList",
                     {},
                     [context](const RoutedRequest& request) {
                       StatusOr<std::vector<storage::TokenRecord>> tokens =
                           context.store().ListTokens();
                       if (!tokens.ok()) return StoreProblem(tokens.status(), request);
                       json items = json::array();
                       for (const auto& token : *tokens) items.push_back(TokenToJson(token));
                       return JsonResponse(200, json{{"tokens", items}}.dump());
                     }});
  routes->push_back({"DELETE",
                     "/v1/tokens/{id}",
                     Role::kAdmin,
                     "Revoke an API token",
                     {204, 401, 403, 404},
                     "",
                     "",
                     {},
                     [context](const RoutedRequest& request) {
                       HttpResponse problem;
                       std::optional<int64_t> id = PathId(request, &problem);
                       if (!id) return problem;
                       Status status = context.store().DeleteToken(*id);
                       if (!status.ok()) return StoreProblem(status, request);
                       HttpResponse response;
                       response.status = 204;
                       return response;
                     }});
}

}  // namespace furrow::api
