-- wrk script of tests/bench/soak.sh: mixed reads and writes against furrowd.
--
--   wrk ... -s soak_mixed.lua URL -- TOKEN FIELD_ID MISSION_ID...
--
-- Each request is drawn (seeded per thread) from: GET a mission, the missions and fields lists,
-- a field, a mission's telemetry page and report (the MISSION_IDs: missions robots run during
-- the soak), the robots; POST a field and POST a mission (planned on the soak field), each
-- with an Idempotency-Key used twice with the same body, so that every second POST is a replay.
-- done() prints, summed over the threads, one line per status code, the replays, and the
-- latency percentiles and request rate in a form soak.sh parses:
--   status 200 12345
--   replayed 321
--   latency_us p50 1234 p90 ... p99 5678 max 91011
--   requests 98765 duration_s 300.0 rps 329.2 errors connect 0 read 0 write 0 timeout 0

local threads = {}
local counter = 0

function setup(thread)
  thread:set("id", counter)
  counter = counter + 1
  table.insert(threads, thread)
end

local token, field_id, missions
local auth, json_headers
local posts = {}  -- per path

function init(args)
  token, field_id = args[1], args[2]
  missions = {}
  for i = 3, #args do table.insert(missions, args[i]) end
  auth = {["Authorization"] = "Bearer " .. token}
  json_headers = {["Authorization"] = "Bearer " .. token, ["Content-Type"] = "application/json"}
  statuses = {}
  replayed = 0
  math.randomseed(1000 + id)
end

local function mission()
  return missions[math.random(#missions)]
end

-- Every key twice in a row on this thread and path, the body a function of the key alone.
local function idempotent_post(path, body_of)
  local n = posts[path] or 0
  posts[path] = n + 1
  local key = string.format("soak-%d-%s-%d", id, path, math.floor(n / 2))
  local headers = {}
  for name, value in pairs(json_headers) do headers[name] = value end
  headers["Idempotency-Key"] = key
  return wrk.format("POST", path, headers, body_of(key))
end

local function field_body(key)
  return string.format(
    '{"name":"%s","boundary":[[0,0],[12,0],[12,6],[0,6]],"obstacles":[[[4,2],[5,2],[5,3],[4,3]]]}',
    key)
end

local function mission_body()
  return string.format('{"field_id":%s,"order":"paper","swath_width_m":1.0}',
                       field_id)
end

function request()
  local r = math.random(100)
  if r <= 25 then
    return wrk.format("GET", "/v1/missions/" .. mission(), auth)
  elseif r <= 35 then
    return wrk.format("GET", "/v1/missions?page_size=50", auth)
  elseif r <= 45 then
    return wrk.format("GET", "/v1/fields?page_size=50", auth)
  elseif r <= 55 then
    return wrk.format("GET", "/v1/fields/" .. field_id, auth)
  elseif r <= 70 then
    return wrk.format("GET", "/v1/missions/" .. mission() .. "/telemetry?limit=1000", auth)
  elseif r <= 75 then
    return wrk.format("GET", "/v1/missions/" .. mission() .. "/report", auth)
  elseif r <= 85 then
    return wrk.format("GET", "/v1/robots", auth)
  elseif r <= 97 then
    return idempotent_post("/v1/fields", field_body)
  else
    return idempotent_post("/v1/missions", mission_body)
  end
end

function response(status, headers, body)
  statuses[status] = (statuses[status] or 0) + 1
  if headers["Idempotent-Replayed"] == "true" then replayed = replayed + 1 end
end

function done(summary, latency, requests)
  local total, total_replayed = {}, 0
  for _, thread in ipairs(threads) do
    for status, count in pairs(thread:get("statuses")) do
      total[status] = (total[status] or 0) + count
    end
    total_replayed = total_replayed + thread:get("replayed")
  end
  local codes = {}
  for status in pairs(total) do table.insert(codes, status) end
  table.sort(codes)
  for _, status in ipairs(codes) do io.write(string.format("status %d %d\n", status, total[status])) end
  io.write(string.format("replayed %d\n", total_replayed))
  io.write(string.format("latency_us p50 %d p90 %d p99 %d max %d\n", latency:percentile(50),
                         latency:percentile(90), latency:percentile(99), latency.max))
  local duration_s = summary.duration / 1e6
  local e = summary.errors
  io.write(string.format("requests %d duration_s %.1f rps %.1f errors connect %d read %d write %d timeout %d\n",
                         summary.requests, duration_s, summary.requests / duration_s, e.connect,
                         e.read, e.write, e.timeout))
end
