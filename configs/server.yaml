# artslam-server configuration (artslam-server -c configs/server.yaml). Every key is optional; the values
# here are the defaults. Command-line flags (--host, --port, --store, --token, --token-file, --workers,
# --log-level) and the ARTSLAM_TOKEN variable override the file. Relative paths are taken from the
# server's working folder. docs/api.md describes the API.

http:
  host: 127.0.0.1          # listen address; anything beyond loopback needs at least one token
  port: 8080               # listen port; 0 = any free port (the server prints "listening on http://HOST:PORT")
  threads: 16              # requests handled at once (event-driven: a slow or idle connection holds no thread)
  read_timeout_s: 30       # a connection that sends nothing for this many seconds is closed
  head_timeout_s: 30       # a request's head (line + headers) must be whole this many seconds after the connection
                           # opened or its previous answer went out, else the connection is closed (slow heads)
  max_connections: 2048    # connections open at once; beyond, new ones are refused
  max_connections_per_client: 512  # connections open at once from one address
  shutdown_timeout_s: 20   # on SIGTERM, how long the exit waits for running processing steps
  web_root: ""             # the built web viewer served at /; "" = the installed one (share/artslam/web), else the build's

store:
  path: artslam.db         # the SQLite store (maps, sessions, scans, keyframes); created if missing
  keep_raw: false          # keep raw scans of done sessions (needed to reprocess them); default for new sessions
  products_dir: ""         # where finished sessions' map products go (session-<id>/); "" = <store path>.products
  scratch_dir: ""          # where downloads are built before they are sent; "" = the system temp folder

workers:
  threads: 2               # sessions mapped at once (each runs the SLAM pipeline; more need more cores)
  scans_per_step: 5        # scans a worker maps before another session gets its turn
  idle_release_s: 60       # a session waiting for scans keeps its pipeline (memory) this long; then it resumes from the store
  max_held: 8              # pipelines held at once by sessions waiting for scans; the longest idle is released first
  # Several artslam-server processes on one PostgreSQL store (docs/deployment.md): sessions are processed under
  # leases in the store, so one process at a time maps a session, and a dead process's sessions are taken over.
  instance: ""             # this process's name in leases; "" = <hostname>:<port> (a restart under it resumes at once)
  lease_s: 10              # a lease not renewed for this long runs out; then another process takes the session over
  poll_ms: 1000            # how often the store is polled for sessions nobody holds and scans sent to other processes

tokens:
  read_write: []           # bearer tokens that may upload and read (at least 8 characters each)
  read_only: []            # bearer tokens that may only read; with no token at all /v1 is open, loopback only
  read_write_file: ""      # a file of read-write tokens, one a line ('#' comments), kept off command lines
  read_only_file: ""       # a file of read-only tokens, one a line

limits:
  max_scan_bytes: 67108864     # largest scan upload body, bytes (a KITTI scan is ~2 MB); larger: 413
  max_json_bytes: 8388608      # largest JSON or OXTS body (GPS, IMU, requests), bytes; larger: 413
  max_json_points: 2000000     # most points a JSON region answer holds; more: 413 (ask for PCD)
  max_answer_points: 20000000  # most points any region answer or export holds; more: 413 (a larger voxel, a smaller box)
  max_heavy_answers: 4         # region points and exports built or sent at once; more: 503 with Retry-After
  max_pending_scans: 5000      # per session, scans received but not yet mapped; more: 429 with Retry-After; 0 = no limit
  max_inflight_uploads: 16     # scan uploads being decoded and stored at once; more: 503 with Retry-After

slam:
  configs: []              # SLAM config overlays for every session, in order (e.g. [configs/kitti.yaml])

log:
  level: info              # debug | info | warn | error (debug logs every request)
