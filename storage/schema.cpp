#include "storage/schema.hpp"

#include <array>

namespace artslam::storage {

namespace {

// Schema v1 (docs/storage.md explains each table). Poses are 12 little-endian doubles (the 3×4 [R|t],
// row-major: exact round trip); matrices are row-major doubles; clouds use storage/cloud_codec.
constexpr std::string_view kSchemaV1 = R"sql(
CREATE TABLE maps (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE CHECK (length(name) > 0),
  origin_latitude REAL,   -- geodetic origin of the map's ENU frame; NULL until the first good GPS fix
  origin_longitude REAL,
  origin_altitude REAL,
  created_at REAL NOT NULL,  -- Unix seconds
  CHECK ((origin_latitude IS NULL) = (origin_longitude IS NULL)
         AND (origin_latitude IS NULL) = (origin_altitude IS NULL))
);

CREATE TABLE sessions (
  id INTEGER PRIMARY KEY,
  map_id INTEGER NOT NULL REFERENCES maps(id) ON DELETE CASCADE,
  name TEXT NOT NULL CHECK (length(name) > 0),
  state TEXT NOT NULL DEFAULT 'receiving'
    CHECK (state IN ('receiving', 'processing', 'done', 'failed')),
  keep_raw INTEGER NOT NULL DEFAULT 0 CHECK (keep_raw IN (0, 1)),  -- keep the inbox once done
  config TEXT NOT NULL DEFAULT '',   -- the effective SlamConfig, as YAML (to_yaml)
  dataset TEXT NOT NULL DEFAULT '',  -- what the caller says about the drive (JSON text)
  error TEXT NOT NULL DEFAULT '',
  expected_scans INTEGER CHECK (expected_scans >= 0),
  scans_received INTEGER NOT NULL DEFAULT 0,  -- distinct seqs ever stored (the inbox is emptied when done)
  created_at REAL NOT NULL,
  updated_at REAL NOT NULL,
  UNIQUE (map_id, name)
);

-- The state machine also lives in the schema, so no writer (a bug, another tool) can skip a step.
CREATE TRIGGER sessions_state_machine BEFORE UPDATE OF state ON sessions
WHEN NEW.state <> OLD.state AND NOT (
  (OLD.state = 'receiving' AND NEW.state IN ('processing', 'failed')) OR
  (OLD.state = 'processing' AND NEW.state IN ('done', 'failed')) OR
  (OLD.state IN ('done', 'failed') AND NEW.state = 'processing'))
BEGIN
  SELECT RAISE(ABORT, 'illegal session state transition');
END;

-- The scan inbox: raw uploads, kept until their session is done (or for good with keep_raw).
CREATE TABLE scans (
  id INTEGER PRIMARY KEY,
  session_id INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  seq INTEGER NOT NULL CHECK (seq >= 0),
  stamp REAL NOT NULL,
  points INTEGER NOT NULL,
  cloud BLOB NOT NULL,
  received_at REAL NOT NULL,
  UNIQUE (session_id, seq)
);

CREATE TABLE gps_fixes (
  session_id INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  stamp REAL NOT NULL,
  latitude REAL NOT NULL,
  longitude REAL NOT NULL,
  altitude REAL NOT NULL,
  covariance BLOB NOT NULL,  -- 3×3, ENU, m²
  status INTEGER NOT NULL,
  satellites INTEGER NOT NULL,
  PRIMARY KEY (session_id, stamp)
) WITHOUT ROWID;

CREATE TABLE imu_samples (
  session_id INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  stamp REAL NOT NULL,
  ax REAL NOT NULL, ay REAL NOT NULL, az REAL NOT NULL,  -- m/s², IMU frame
  wx REAL NOT NULL, wy REAL NOT NULL, wz REAL NOT NULL,  -- rad/s
  qw REAL, qx REAL, qy REAL, qz REAL,                    -- orientation, when the unit gives it
  PRIMARY KEY (session_id, stamp)
) WITHOUT ROWID;

-- Keyframes: the small columns here (listed and scanned), the blobs in keyframe_data.
CREATE TABLE keyframes (
  kf INTEGER PRIMARY KEY,  -- store-wide key; the R*Tree row of the keyframe has the same id
  session_id INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  keyframe_id INTEGER NOT NULL CHECK (keyframe_id >= 0),  -- index in its session
  scan_seq INTEGER NOT NULL,
  stamp REAL NOT NULL,
  accum_distance REAL NOT NULL,
  odom BLOB NOT NULL,       -- tracker pose, odometry frame
  optimized BLOB NOT NULL,  -- pose-graph pose, map frame
  floor BLOB,               -- plane a, b, c, d in the sensor frame, or NULL
  imu BLOB,                 -- the IMU sample attached to the keyframe, or NULL
  points INTEGER NOT NULL,
  -- bounds of the cloud in its sensor frame; the map-frame box in keyframe_bounds follows from the pose
  min_x REAL NOT NULL, min_y REAL NOT NULL, min_z REAL NOT NULL,
  max_x REAL NOT NULL, max_y REAL NOT NULL, max_z REAL NOT NULL,
  UNIQUE (session_id, keyframe_id)
);

CREATE TABLE keyframe_data (
  kf INTEGER PRIMARY KEY REFERENCES keyframes(kf) ON DELETE CASCADE,
  cloud BLOB NOT NULL,  -- filtered cloud with intensity, sensor frame (cloud_codec)
  scan_context BLOB     -- the Scan Context descriptor, or NULL
);

-- Map-frame (ENU) bounds of each keyframe's cloud under its optimised pose. The map id is a degenerate
-- first dimension, so the maps of one store (all near their own origin) do not share index pages.
CREATE VIRTUAL TABLE keyframe_bounds USING rtree(kf, min_map, max_map, min_x, max_x, min_y, max_y, min_z, max_z);

-- Virtual tables take no foreign keys: the R*Tree row goes with its keyframe (cascades included).
CREATE TRIGGER keyframes_drop_bounds AFTER DELETE ON keyframes
BEGIN
  DELETE FROM keyframe_bounds WHERE kf = OLD.kf;
END;

CREATE TABLE edges (
  id INTEGER PRIMARY KEY,
  session_id INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  type TEXT NOT NULL CHECK (type IN ('odometry', 'loop', 'floor', 'gps', 'imu', 'prior')),
  from_keyframe INTEGER NOT NULL,
  to_keyframe INTEGER,       -- NULL for unary constraints (GPS, floor, IMU, prior)
  measurement BLOB NOT NULL,  -- doubles: a pose (12) for relative edges, else the measured vector
  information BLOB NOT NULL,  -- n×n doubles (6×6 for relative edges, [rotation, translation])
  fitness REAL,
  FOREIGN KEY (session_id, from_keyframe) REFERENCES keyframes(session_id, keyframe_id) ON DELETE CASCADE,
  FOREIGN KEY (session_id, to_keyframe) REFERENCES keyframes(session_id, keyframe_id) ON DELETE CASCADE
);
CREATE UNIQUE INDEX edges_by_endpoints ON edges(session_id, type, from_keyframe, ifnull(to_keyframe, -1));
CREATE INDEX edges_by_from ON edges(session_id, from_keyframe);
CREATE INDEX edges_by_to ON edges(session_id, to_keyframe);

-- The tracker's pose of every scan (odometry frame) and the keyframe it follows.
CREATE TABLE frame_poses (
  session_id INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  seq INTEGER NOT NULL,
  stamp REAL NOT NULL,
  pose BLOB NOT NULL,
  keyframe_id INTEGER NOT NULL,
  flags INTEGER NOT NULL,  -- 1 keyframe, 2 matched, 4 degraded
  fitness REAL,
  degraded_reason TEXT NOT NULL DEFAULT '',
  PRIMARY KEY (session_id, seq)
) WITHOUT ROWID;

-- Opaque bytes the pipeline saves to resume a session, with the last scan they include.
CREATE TABLE frontend_state (
  session_id INTEGER PRIMARY KEY REFERENCES sessions(id) ON DELETE CASCADE,
  last_seq INTEGER,
  state BLOB NOT NULL,
  saved_at REAL NOT NULL
);
)sql";

// v2: a session's ground truth (what the client sent, LiDAR frame, pose 0 = identity), one pose per scan
// seq, replaced as a whole; an input like the inbox, so a reprocess keeps it.
constexpr std::string_view kSchemaV2 = R"sql(
CREATE TABLE ground_truth (
  session_id INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  seq INTEGER NOT NULL CHECK (seq >= 0),
  pose BLOB NOT NULL,  -- 12 doubles, as frame_poses
  PRIMARY KEY (session_id, seq)
) WITHOUT ROWID;
)sql";

// v3: the metric information of the registration that placed each keyframe against the previous one (6×6
// doubles, NULL when none did), so a resumed session weights its odometry edges as the first run did.
constexpr std::string_view kSchemaV3 = R"sql(
ALTER TABLE keyframes ADD COLUMN odom_information BLOB;
)sql";

// v4: session leases (several server processes on one store: who processes which session until when) and the
// log of their claims and releases. storage/lease_repository.cpp.
constexpr std::string_view kSchemaV4 = R"sql(
CREATE TABLE session_leases (
  session_id INTEGER PRIMARY KEY REFERENCES sessions(id) ON DELETE CASCADE,
  owner TEXT NOT NULL CHECK (length(owner) > 0),
  claimed_at REAL NOT NULL,
  expires_at REAL NOT NULL
);
CREATE TABLE lease_log (
  id INTEGER PRIMARY KEY,
  session_id INTEGER NOT NULL,  -- no reference: the log outlives a deleted session
  owner TEXT NOT NULL,
  event TEXT NOT NULL CHECK (event IN ('claim', 'release')),
  previous_owner TEXT NOT NULL DEFAULT '',
  previous_expires_at REAL NOT NULL DEFAULT 0,
  at REAL NOT NULL
);
CREATE INDEX lease_log_by_session ON lease_log(session_id, id);
)sql";

// v5: many drives, one map (issue 17). The sessions a session was placed among (fixed when it first ran, so a
// resume joins the same map), how each session came to be in the map frame, and the loops that join a session's
// keyframes to keyframes of earlier sessions; localisation-only sessions. storage/placement_repository.cpp.
constexpr std::string_view kSchemaV5 = R"sql(
-- A localisation-only session is placed in its map and keeps its trajectory, but changes nothing of the map: its
-- keyframes stay out of the spatial index (region queries, exports, extents) and it is no session's prior.
ALTER TABLE sessions ADD COLUMN localize INTEGER NOT NULL DEFAULT 0 CHECK (localize IN (0, 1));
CREATE TABLE session_priors (
  session_id INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  prior_session_id INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  PRIMARY KEY (session_id, prior_session_id)
) WITHOUT ROWID;
CREATE TABLE session_placements (
  session_id INTEGER PRIMARY KEY REFERENCES sessions(id) ON DELETE CASCADE,
  -- first: the session's own frame became the map's; gps: its GPS put it in the map's ENU frame; lidar: placed
  -- by relocalisation against the map keyframe below
  method TEXT NOT NULL CHECK (method IN ('first', 'gps', 'lidar')),
  keyframe_id INTEGER,            -- lidar: the keyframe that was matched...
  confirmed_keyframe_id INTEGER,  -- ...and the later one that confirmed it
  map_session_id INTEGER REFERENCES sessions(id) ON DELETE CASCADE,
  map_keyframe_id INTEGER,
  fitness REAL, overlap REAL, scan_context_distance REAL,
  searches INTEGER,
  placed_at REAL NOT NULL,
  CHECK ((method = 'lidar') = (keyframe_id IS NOT NULL AND map_session_id IS NOT NULL AND map_keyframe_id IS NOT NULL))
);
CREATE TABLE cross_session_edges (
  session_id INTEGER NOT NULL,
  keyframe_id INTEGER NOT NULL,
  map_session_id INTEGER NOT NULL,
  map_keyframe_id INTEGER NOT NULL,
  measurement BLOB NOT NULL,   -- the session's keyframe in the map keyframe's frame (12 doubles, as edges)
  information BLOB NOT NULL,   -- 6×6, [rotation, translation]
  fitness REAL,
  PRIMARY KEY (session_id, keyframe_id, map_session_id, map_keyframe_id),
  FOREIGN KEY (session_id, keyframe_id) REFERENCES keyframes(session_id, keyframe_id) ON DELETE CASCADE,
  FOREIGN KEY (map_session_id, map_keyframe_id) REFERENCES keyframes(session_id, keyframe_id) ON DELETE CASCADE
) WITHOUT ROWID;
CREATE INDEX cross_session_edges_by_map_keyframe ON cross_session_edges(map_session_id, map_keyframe_id);
-- Sessions mapped before: those whose GPS put them in their map's ENU frame (they have GPS edges, which the back
-- end adds only in that frame), and in a map without an origin its first done session (its frame is the map's).
INSERT INTO session_placements (session_id, method, placed_at)
  SELECT s.id, 'gps', s.updated_at FROM sessions s JOIN maps m ON m.id = s.map_id
  WHERE s.state = 'done' AND m.origin_latitude IS NOT NULL
    AND EXISTS (SELECT 1 FROM edges e WHERE e.session_id = s.id AND e.type = 'gps');
INSERT INTO session_placements (session_id, method, placed_at)
  SELECT s.id, 'first', s.updated_at FROM sessions s JOIN maps m ON m.id = s.map_id
  WHERE s.state = 'done' AND m.origin_latitude IS NULL
    AND s.id = (SELECT min(t.id) FROM sessions t WHERE t.map_id = s.map_id AND t.state = 'done');
)sql";

// v6: the map-level graph (issue 17). An optimisation of a map's sessions together, asked for when a session
// with loops to earlier sessions is done (pending survives a crash: it is run again from the same stored graph),
// and the earlier versions of every trajectory it moved: keyframes.optimized is the latest version; a keyframe's
// pose in version v is its trajectory_versions row with the smallest version >= v, else the latest.
// storage/map_graph_repository.cpp.
constexpr std::string_view kSchemaV6 = R"sql(
ALTER TABLE sessions ADD COLUMN trajectory_version INTEGER NOT NULL DEFAULT 0;
ALTER TABLE maps ADD COLUMN graph_version INTEGER NOT NULL DEFAULT 0;  -- bumped by each applied optimisation
CREATE TABLE map_optimizations (
  id INTEGER PRIMARY KEY,
  map_id INTEGER NOT NULL REFERENCES maps(id) ON DELETE CASCADE,
  session_id INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,  -- the session whose joining asked for it
  state TEXT NOT NULL CHECK (state IN ('pending', 'done', 'failed', 'skipped')),
  requested_at REAL NOT NULL,
  finished_at REAL,
  sessions INTEGER, free_keyframes INTEGER, fixed_keyframes INTEGER, edges INTEGER, iterations INTEGER,
  initial_cost REAL, final_cost REAL, ms REAL, max_shift REAL,
  links INTEGER,  -- loops it found to sessions mapped at the same time as the joining one
  error TEXT NOT NULL DEFAULT ''
);
CREATE INDEX map_optimizations_by_map ON map_optimizations(map_id, id);
CREATE UNIQUE INDEX map_optimizations_one_pending ON map_optimizations(session_id) WHERE state = 'pending';
CREATE TABLE session_versions (
  session_id INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  version INTEGER NOT NULL CHECK (version > 0),  -- version 0 is what the session's own back end left
  optimization_id INTEGER REFERENCES map_optimizations(id) ON DELETE SET NULL,
  created_at REAL NOT NULL,
  PRIMARY KEY (session_id, version)
) WITHOUT ROWID;
CREATE TABLE trajectory_versions (
  session_id INTEGER NOT NULL,
  keyframe_id INTEGER NOT NULL,
  version INTEGER NOT NULL CHECK (version >= 0),
  optimized BLOB NOT NULL,  -- the keyframe's pose in that version, as keyframes.optimized
  PRIMARY KEY (session_id, keyframe_id, version),
  FOREIGN KEY (session_id, keyframe_id) REFERENCES keyframes(session_id, keyframe_id) ON DELETE CASCADE
) WITHOUT ROWID;
)sql";

constexpr std::array<Migration, 6> kMigrations{
    {{1, kSchemaV1}, {2, kSchemaV2}, {3, kSchemaV3}, {4, kSchemaV4}, {5, kSchemaV5}, {6, kSchemaV6}}};

}  // namespace

std::span<const Migration> schema_migrations() { return kMigrations; }
int current_schema_version() { return kMigrations.back().version; }

}  // namespace artslam::storage
