@0xb1029d44a5dc60d8;
# The K10 protocol between k10-display, k10-image-server and k10-raytracer (DESIGN.md).
# Every ZeroMQ message body is one Cap'n Proto `Envelope` (flat array, unpacked); the server's
# ROUTER sockets prepend the peer's routing id as a separate frame. Receivers check `version`
# before anything else and reject (with a log line) what they do not understand.

$import "/capnp/c++.capnp".namespace("k10::proto");

const protocolVersion :UInt32 = 7;
# 2: tile jobs and tile results travel in lists (TileJobs, TileResults), several per message.
# 3: pixel encodings negotiated in the hellos (lz4 beside rgb8); FrameStats has wire bytes.
# 4: model hashes are BLAKE2b (64 hex digits); FrameStats has the trust counters (liars, expired
#    jobs); CURVE and the ZAP allowlist (outside the schema) guard the ports.
# 5: View has an up axis and a roll; ServerInfo has the model's up axis and bounding box;
#    FrameStats has the tiles per client.
# 6: a real level t (geomorphs) in FrameRequest, FrameStarted and TileJob (levelT; level is
#    floor(t)); CancelJobs / JobsDropped: clients drop the unstarted jobs of superseded frames.
# 7: progressive antialiasing and the look: FrameRequest asks for `samples` passes and a Look;
#    the server runs passes 0..samples-1 of a still camera as successive frames (FrameStarted,
#    TileJob and FrameStats say which pass); TileJob carries the Look.

struct View {
  # Same meaning as --view AZ,EL,DIST,PANX,PANY (k10/render_types.hpp ViewSpec).
  azimuthDeg   @0 :Float64;
  elevationDeg @1 :Float64;
  distance     @2 :Float64;
  panX         @3 :Float64;    # 0 from senders that do not pan
  panY         @4 :Float64;
  up           @5 :UInt8;      # UpAxis code (k10/up_axis.hpp): 0 z, 1 y, 2 x, 3 -z, 4 -y, 5 -x
  rollDeg      @6 :Float64;
}

struct Look {
  # How a shaded image looks (k10/view/render_types.hpp LookSpec; k10-render --colour,
  # --background, --light). Masks ignore it.
  albedoR          @0 :Float64;  # object colour, linear light, each in [0, 1]
  albedoG          @1 :Float64;
  albedoB          @2 :Float64;
  backgroundTop    @3 :UInt32;   # gamma-encoded 0xRRGGBB of row 0
  backgroundBottom @4 :UInt32;   # of the last row (equal to the top: a plain colour)
  light            @5 :UInt8;    # LightKind: 0 camera, 1 headlight, 2 direction
  lightAzimuthDeg  @6 :Float64;  # light 2: where the key light comes from
  lightElevationDeg @7 :Float64;
  colourBy         @8 :UInt8;    # ColourBy: 0 the albedo, 1 level error (the model's reference
                                 # distance field; the server refuses it for a model without)
}

enum RenderMode {
  blend @0;
  unionOfBalls @1;
}

struct Rect {
  x0     @0 :Int32;
  y0     @1 :Int32;
  width  @2 :Int32;
  height @3 :Int32;
}

enum PixelEncoding {
  rgb8 @0;   # raw RGB8, rows top to bottom, stride 3 * width
  lz4  @1;   # one LZ4 block (no frame header) of the rgb8 bytes (k10/tile_codec.hpp)
}

# ---- client <-> server ---------------------------------------------------------------------

struct ClientHello {
  threads      @0 :UInt32;
  maxInFlight  @1 :UInt32;       # tiles the client wants to hold at once (server clamps it)
  modelHash    @2 :Text;         # empty: the client has no model and will ask for it
  capabilities @3 :List(Text);   # e.g. "blend", "union", "mask", "rgb8"
  name         @4 :Text;         # host:pid, for logs
  encodings    @5 :List(PixelEncoding);  # what the client can produce; empty: rgb8 only
}

struct Welcome {
  accepted    @0 :Bool;
  reason      @1 :Text;          # why a client was refused (model hash mismatch, version, ...)
  modelHash   @2 :Text;          # the hash the cluster renders
  modelSize   @3 :UInt64;        # bytes of the model file (0 when the server cannot serve it)
  maxInFlight @4 :UInt32;        # credits granted to this client
  heartbeatMs @5 :UInt32;
}

struct ModelRequest {
  hash   @0 :Text;
  offset @1 :UInt64;
}

struct ModelChunk {
  hash      @0 :Text;
  offset    @1 :UInt64;
  totalSize @2 :UInt64;
  data      @3 :Data;
}

struct ClientReady {
  # Sent once the client holds the model: from now on the server may send tile jobs.
  modelHash @0 :Text;
}

struct TileJob {
  # Everything needed to render the tile: clients keep no frame state.
  frameId @0 :UInt64;
  tileId  @1 :UInt32;
  view    @2 :View;
  level   @3 :UInt32;
  mode    @4 :RenderMode;
  mask    @5 :Bool;
  width   @6 :UInt32;
  height  @7 :UInt32;
  rect    @8 :Rect;
  encoding @9 :PixelEncoding;    # how to send the pixels back (one the client offered)
  levelT  @10 :Float64;          # the level t in [0, L] (level = floor(t)); between two stored
                                 # levels a geomorph (k10/model/level_morph.hpp)
  samplePass @11 :UInt32;        # the jittered sample pass to trace (k10/view/sample_pass.hpp)
  look    @12 :Look;
}

struct TileJobs {
  # The jobs for a client's free credits, in one message: one message per tile was what routing
  # spent its time on (wake-ups and system calls, not bytes). Every job is self-contained.
  jobs @0 :List(TileJob);
}

struct TileResult {
  frameId  @0 :UInt64;
  tileId   @1 :UInt32;
  rect     @2 :Rect;
  encoding @3 :PixelEncoding;
  pixels   @4 :Data;
  renderMs @5 :Float64;
}

struct TileResults {
  # Finished tiles in one message: from a client, the results it rendered back to back; from the
  # server to the display, every tile validated since the server's input was last idle.
  results @0 :List(TileResult);
}

struct CancelJobs {
  # Server -> client: a camera change superseded the frames before `frameId`; drop their jobs
  # that are not started yet and say which (JobsDropped), so their credits come back at once.
  frameId @0 :UInt64;
}

struct DroppedJob {
  frameId @0 :UInt64;
  tileId  @1 :UInt32;
}

struct JobsDropped {
  # Client -> server: the jobs a CancelJobs made this client drop, never rendered.
  jobs @0 :List(DroppedJob);
}

struct Heartbeat {
  sentUs  @0 :UInt64;            # sender's steady clock, for logs
  clients @1 :UInt32;            # server -> display: live clients
}

struct Bye {
  reason @0 :Text;
}

# ---- display <-> server --------------------------------------------------------------------

struct FrameRequest {
  # A new camera: supersedes the frame in progress.
  requestId @0 :UInt64;
  view      @1 :View;
  level     @2 :UInt32;
  mode      @3 :RenderMode;
  mask      @4 :Bool;
  width     @5 :UInt32;
  height    @6 :UInt32;
  levelT    @7 :Float64;         # the level t in [0, L]; level is floor(t)
  samples   @8 :UInt32;          # sample passes wanted while the camera stays (0 or 1: one)
  look      @9 :Look;            # absent: the default look
}

struct FrameStarted {
  requestId @0 :UInt64;
  frameId   @1 :UInt64;
  tiles     @2 :UInt32;
  width     @3 :UInt32;
  height    @4 :UInt32;
  level     @5 :UInt32;
  levelT    @6 :Float64;
  samplePass @7 :UInt32;         # which pass of the request this frame is (0 first)
  samples   @8 :UInt32;          # passes the request will get unless a new camera comes
}

struct FrameRejected {
  requestId @0 :UInt64;
  reason    @1 :Text;
}

struct FrameStats {
  frameId       @0 :UInt64;
  tiles         @1 :UInt32;
  clients       @2 :UInt32;      # clients that rendered at least one tile of the frame
  liveClients   @3 :UInt32;
  elapsedMs     @4 :Float64;     # request received -> last tile forwarded
  firstTileMs   @5 :Float64;     # request received -> first tile forwarded
  droppedTiles  @6 :UInt64;      # late results of superseded frames (server total)
  requeuedTiles @7 :UInt32;      # tiles of this frame re-queued after a client died or missed
                                 # a job's deadline
  wireBytes     @8 :UInt64;      # bytes of the tile-result messages sent to the display
  pixelBytes    @9 :UInt64;      # the same tiles as raw RGB8 (3 * width * height)
  clientBytes   @10 :UInt64;     # encoded pixel bytes of this frame's tiles from the clients
  # Trust (server totals since start).
  liarsDropped  @11 :UInt64;     # clients dropped because spot checks caught them
  lastLiar      @12 :Text;       # the name of the last of them
  jobsExpired   @13 :UInt64;     # jobs re-issued after their deadline
  clientNames   @14 :List(Text);   # the clients that rendered tiles of this frame (host:pid),
  clientTiles   @15 :List(UInt32); # and how many each (same order), for the HUD's load bars
  cancelledJobs @16 :UInt64;     # jobs of superseded frames clients dropped unrendered (total)
  samplePass    @17 :UInt32;     # the pass this frame was
}

struct LevelInfo {
  level        @0 :UInt32;
  primitives   @1 :UInt32;
  iou          @2 :Float64;
  hausdorffVox @3 :Float64;
  hausdorffRel @4 :Float64;
  measured     @5 :Bool;
}

struct DisplayHello {
  name      @0 :Text;
  encodings @1 :List(PixelEncoding);  # what the display accepts, preferred first; empty: rgb8
}

struct ServerInfo {
  modelHash @0 :Text;            # empty until the server knows the model
  levels    @1 :List(LevelInfo);
  tileSize  @2 :UInt32;
  clients   @3 :UInt32;
  upAxis    @4 :UInt8;           # the model's up convention (UpAxis code)
  boundsMin @5 :List(Float64);   # the model grid's bounding box (x, y, z), for framing the view
  boundsMax @6 :List(Float64);
}

struct Reject {
  # The server's answer to a message it could not accept (also logged).
  reason @0 :Text;
}

struct Envelope {
  version @0 :UInt32;
  body :union {
    clientHello   @1 :ClientHello;
    welcome       @2 :Welcome;
    modelRequest  @3 :ModelRequest;
    modelChunk    @4 :ModelChunk;
    clientReady   @5 :ClientReady;
    tileJobs      @6 :TileJobs;
    tileResults   @7 :TileResults;
    heartbeat     @8 :Heartbeat;
    bye           @9 :Bye;
    frameRequest  @10 :FrameRequest;
    frameStarted  @11 :FrameStarted;
    frameRejected @12 :FrameRejected;
    frameStats    @13 :FrameStats;
    displayHello  @14 :DisplayHello;
    serverInfo    @15 :ServerInfo;
    reject        @16 :Reject;
    cancelJobs    @17 :CancelJobs;
    jobsDropped   @18 :JobsDropped;
  }
}
