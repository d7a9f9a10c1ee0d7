$schema: "https://json-schema.org/draft/2020-12/schema"
title: partmorph workflow configuration
description: >
  One experiment: a database (a directory of meshes in vertex correspondence,
  or a generated family) and the parameters of every stage. Each stage's
  results go to <results>/<database.name>/<stage>/<version>/, the version
  being a hash of the stage's parameters and inputs.
type: object
additionalProperties: false
required: [database]
properties:
  results:
    type: string
    minLength: 1
    default: results
    description: Root directory of all outputs.
  database:
    type: object
    additionalProperties: false
    required: [name]
    description: >
      The shapes: `path`, a directory of meshes, or else `generate`, a
      generated family (`path` wins when both are set, so an experiment
      config that sets `path` overrides the default generated database).
    properties:
      name:
        type: string
        pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*$"
        description: Name used in output paths (e.g. hand, scape).
      path:
        type: [string, "null"]
        default: null
        description: Directory of OFF/OBJ/PLY meshes with identical faces, relative to the working directory.
      generate:
        type: [object, "null"]
        additionalProperties: false
        description: A generated articulated family (partmorph.synthetic).
        properties:
          kind:
            type: string
            enum: [humanoid, hand]
            default: humanoid
            description: Which character.
          shapes:
            type: integer
            minimum: 2
            maximum: 100000
            default: 24
            description: Number of poses (pose_000 is the rest pose; names are zero-padded to as many digits as the count, pose_00000 for 10000 shapes).
          seed:
            type: integer
            minimum: 0
            maximum: 4294967295
            default: 0
            description: Seed of the random poses.
          resolution:
            type: [integer, "null"]
            minimum: 24
            maximum: 400
            default: null
            description: Marching-cubes grid resolution (null = the kind's default).
    anyOf:
      - required: [path]
        properties: {path: {type: string}}
      - required: [generate]
        properties: {generate: {type: object}}
  segment:
    type: object
    additionalProperties: false
    default: {}
    properties:
      parts:
        type: integer
        minimum: 1
        maximum: 1000
        default: 6
        description: Number of automatic near-rigid parts (ignored when labels is set).
      labels:
        type: [string, "null"]
        default: null
        description: Part label file (one integer per vertex, or JSON/YAML part name -> vertex indices).
      dominant:
        type: [string, "null"]
        default: null
        description: Name of the dominant part (null = the largest part).
      max_shapes:
        type: integer
        minimum: 1
        maximum: 1000
        default: 64
        description: At most this many shapes (evenly spaced) feed the automatic segmentation.
  align:
    type: object
    additionalProperties: false
    default: {}
    properties:
      reference:
        type: [string, "null"]
        default: null
        description: >
          Shape every other shape is aligned to, whose areas also choose the
          segmentation's dominant part (null = the first shape).
  graphs:
    type: object
    additionalProperties: false
    default: {}
    description: >
      The per-part Eq. 2 graphs (rule graphs): complete graphs, as in the
      paper, up to `dense_max_shapes` shapes; k-nearest-neighbour graphs
      beyond (their summary.json says which). A query whose k-NN graph cannot
      connect its pair widens that part's graph (2k, 4k, ... up to the
      complete graph) and its summary records the k as widened_neighbours.
    properties:
      neighbours:
        type: integer
        minimum: 1
        maximum: 1000
        default: 32
        description: >
          k, the neighbours of every shape in a k-nearest-neighbour graph (at
          most the shape count - 1 are kept); memory 28 to 40 x shapes x k
          bytes per part (the neighbour lists and the adjacency a query
          walks).
      dense_max_shapes:
        type: integer
        minimum: 0
        maximum: 10000
        default: 2000
        description: >
          The largest database whose graphs are complete (8 x shapes^2 bytes
          per part); 0 = k-nearest-neighbour graphs always.
  interpolate:
    type: object
    additionalProperties: false
    default: {}
    properties:
      pairs:
        type: array
        default: []
        description: Explicit (source, target) shape name pairs.
        items:
          type: array
          items: {type: string}
          minItems: 2
          maxItems: 2
      random_pairs:
        type: integer
        minimum: 0
        maximum: 10000
        default: 0
        description: Number of extra random distinct pairs (seeded by pairs_seed).
      pairs_seed:
        type: integer
        minimum: 0
        maximum: 4294967295
        default: 0
        description: Seed of the random pairs.
      frames:
        type: integer
        minimum: 3
        maximum: 10000
        default: 7
        description: Frames per sequence, alpha = i / (frames - 1); at least 3, as the evaluation scores the in-betweens.
      methods:
        type: array
        default: [parts, paper, whole, linear]
        minItems: 1
        uniqueItems: true
        items:
          type: string
          enum: [parts, paper, whole, linear, arap]
        description: >
          parts = gradient-domain part-based interpolation (Ours), paper = the
          paper's method as published, whole = M1, linear = M2, arap = M5.
      prune_factor:
        type: number
        exclusiveMinimum: 0
        default: 1.5
        description: Prune graph edges heavier than this x the mean edge weight.
      seam_width:
        type: integer
        minimum: 0
        maximum: 1000
        default: 2
        description: Vertex rings on each side of a seam that are smoothed (method paper).
      blend_width:
        type: integer
        minimum: 0
        maximum: 1000
        default: 0
        description: >
          Method paper: rings on each side of a seam whose vertices blend their
          own part's motion with the part's across the seam (1/2 on the seam,
          falling linearly); 0 = the paper's merge (translation + Taubin only).
      taubin_passes:
        type: integer
        minimum: 0
        maximum: 1000
        default: 20
        description: At most this many Taubin smoothing passes on the seams (method paper).
      avoid:
        type: array
        default: []
        uniqueItems: true
        items:
          type: string
        description: >
          Shape names that no path may pass through (the source and target of
          a query are always allowed).
      avoid_self_intersecting:
        type: [boolean, "null"]
        default: null
        description: >
          Every part avoids the shapes in which that part self-intersects
          (found once per database, rule intersections); null = each method's
          own choice: yes for parts, whose parts are aware of each other this
          way, no for the paper's methods (paper, whole).
      stretch:
        type: string
        enum: [ends, path, auto]
        default: auto
        description: >
          Method parts: where each face's stretch comes from. ends = straight
          from the source's to the target's (the ends' form; a path through
          other people lends only their poses, each part's rigid turn);
          path = its shape follows the path and only its scale goes from end
          to end (for databases of one subject); auto = path where the
          measured (not synthesized) shapes' surface areas spread by less
          than 5 % (one subject), else ends.
      progress:
        type: string
        enum: [index, length]
        default: length
        description: >
          Method parts: how far along its path each part is at an alpha.
          index = by its path shapes' index, as the paper's Bezier curves;
          length = by its path's length (each step the L2 distance of the
          part's vertices), so that all parts progress alike however unevenly
          their paths are spaced.
      contact_routes:
        type: integer
        minimum: 0
        maximum: 100
        default: 0
        description: >
          Method parts: every part, the dominant one too, tries its this many
          shortest routes through one other shape and keeps the one whose
          in-betweens have the fewest self-intersecting triangles (0 = the
          shortest paths), in the interpolate jobs and the augmentation's
          samples alike. Each try solves and tests the frames: seconds per
          query.
  evaluate:
    type: object
    additionalProperties: false
    default: {}
    properties:
      parts:
        type: array
        default: []
        items: {type: integer, minimum: 1, maximum: 1000}
        description: Part counts to evaluate besides segment.parts (the paper's, e.g. [2, 5, 9]); empty with a label file (segment.labels).
      pairs:
        type: integer
        minimum: 1
        maximum: 10000
        default: 20
        description: >
          Number of random evaluation pairs (capped at all ordered pairs);
          never an augmentation pair, either way round (see augment.pairs).
      seed:
        type: integer
        minimum: 0
        maximum: 4294967295
        default: 0
        description: Seed of the evaluation pairs.
      methods:
        type: array
        default: [parts, paper, whole, linear, arap]
        minItems: 1
        uniqueItems: true
        items:
          type: string
          enum: [parts, paper, whole, linear, arap]
        description: Methods scored (Ours, Paper, M1, M2, M5); the in-betweens are the interior frames of interpolate.frames.
      cache:
        type: [string, "null"]
        default: null
        description: >
          Directory of cached fTetWild results, keyed by the mesh's content
          (null = $XDG_CACHE_HOME/partmorph/tetwild or ~/.cache/partmorph/tetwild).
          fTetWild is not deterministic, so sharing the cache is what makes
          V repeatable from one run (and results directory) to the next.
      backend:
        type: string
        enum: [fast, tetwild]
        default: fast
        description: Volume backend of V (fast = exact self-union volume; tetwild = fTetWild per frame).
  export:
    type: object
    additionalProperties: false
    default: {}
    properties:
      format:
        type: string
        enum: [ply, obj, "off"]
        default: ply
        description: Mesh format of the exported frames.
  augment:
    type: object
    additionalProperties: false
    default: {}
    description: >
      Database augmentation (the paper's Section 5.3.2), run by the target
      `augmentation`: the part-based sequences of `pairs` random pairs are
      sampled, scored, and the samples of least volume change (`rank`) join
      the database as a new database `name`, evaluated like the original.
    properties:
      pairs:
        type: integer
        minimum: 0
        maximum: 10000
        default: 0
        description: >
          Number of random unordered pairs (the paper's 100); 0 disables
          augmentation. The evaluation avoids them whenever this is not 0,
          also when the target `augmentation` does not run: an evaluation
          pair drawn (evaluate.pairs, evaluate.seed) that is one of them, in
          either direction, is replaced by a further draw, so this count and
          augment.seed can change the pairs of the main tables. (In
          config/config.yaml they do not: its 3 evaluation pairs are those
          of augment.pairs 0.)
      seed:
        type: integer
        minimum: 0
        maximum: 4294967295
        default: 0
        description: Seed of the augmentation pairs; a new seed makes a new version.
      samples:
        type: integer
        minimum: 1
        maximum: 10000
        default: 10
        description: Samples per pair, at alpha = i / (samples + 1), i = 1..samples.
      admit_count:
        type: [integer, "null"]
        minimum: 1
        maximum: 100000000
        default: null
        description: Number of samples admitted (lowest `rank` first).
      admit_fraction:
        type: [number, "null"]
        exclusiveMinimum: 0
        maximum: 1
        default: null
        description: >
          Fraction of the scored samples admitted. With neither this nor
          admit_count, the database grows by the paper's ratio (71 -> 200).
      rank:
        type: string
        enum: [auto, V_lerp, V]
        default: auto
        description: >
          What the samples are ranked by, lowest admitted first: V, the
          volume change from the mean of the pair's two volumes (the
          paper's), or V_lerp, from the straight line between them; auto:
          V for a database of one subject, V_lerp for one of several (the
          test the stretch auto makes: the measured shapes' surface areas
          spread by less than 5 %), where V would count a pair's difference
          in volume times |alpha - 1/2| against every sample.
      backend:
        type: string
        enum: [fast, tetwild]
        default: fast
        description: Volume backend of the samples' V and V_lerp.
      name:
        type: [string, "null"]
        pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*$"
        default: null
        description: Name of the augmented database (default <database.name>-A); not the name of a results folder another database's ingest wrote.
  render:
    type: object
    additionalProperties: false
    default: {}
    description: >
      Pictures of the main part count (rules/render.smk): the segmentation,
      and for the first `pairs` interpolation pairs a filmstrip, the methods
      side by side, a GIF, the parts' paths over the database (MDS) and a
      viewer page. One camera per database, fitted to all its shapes.
    properties:
      pairs:
        type: integer
        minimum: 0
        maximum: 10000
        default: 1
        description: How many of the interpolation pairs (in order) are rendered.
      up:
        description: Axis shown upwards ("x", "-y", ... or [x, y, z]); null = the template's longest axis.
        default: null
        oneOf:
          - type: "null"
          - type: string
            enum: [x, y, z, -x, -y, -z]
          - type: array
            items: {type: number}
            minItems: 3
            maxItems: 3
      view:
        description: Axis from the shapes towards the camera; null = the template's thinnest axis.
        default: null
        oneOf:
          - type: "null"
          - type: string
            enum: [x, y, z, -x, -y, -z]
          - type: array
            items: {type: number}
            minItems: 3
            maxItems: 3
      height:
        type: integer
        minimum: 64
        maximum: 4096
        default: 360
        description: Height in pixels of one rendered shape.
      gif_steps:
        type: integer
        minimum: 1
        maximum: 100
        default: 4
        description: GIF pictures per step between consecutive frames (linear between them, as the .glb plays).
