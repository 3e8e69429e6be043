openapi: 3.1.0
info:
  title: jawqc
  description: 'HTTP API of jawqc: parts, jaw designs, tolerance classes (Problem (2)), stateless admissibility

    checks (Problem (1)) and scan inspections of machined gripper jaws.


    Authenticate with an API key (`X-API-Key: <key>` or `Authorization: Bearer <key>`); roles

    operator < engineer < admin. Errors are RFC 9457 `application/problem+json` with a stable

    `type` (`urn:jawqc:problem:<kind>`); see docs/api.md for the catalogue.

    '
  version: 0.1.0
paths:
  /healthz:
    get:
      tags:
      - operations
      summary: Process is alive
      operationId: operations-healthz
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Health'
  /readyz:
    get:
      tags:
      - operations
      summary: 'A write would succeed: database, data directory and job pool'
      description: 'Ready exactly when an upload would be stored: the database takes a real write (within

        min(busy timeout, 2 s) of lock wait) and is still the file opened, the data directory

        has `JAWQC_MIN_FREE_BYTES` free and takes a real write, and the job pool runs.'
      operationId: operations-readyz
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Readiness'
        '503':
          description: Not ready (`Retry-After`)
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Readiness'
  /metrics:
    get:
      tags:
      - operations
      summary: Prometheus metrics
      operationId: operations-metrics
      responses:
        '200':
          description: Prometheus text format
          content:
            text/plain: {}
  /v1/parts:
    post:
      tags:
      - parts
      summary: Create Part
      description: 'Create a part (the name is unique: 409 when taken).'
      operationId: parts-create_part
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/PartCreate'
      responses:
        '201':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/PartPublic'
        '400':
          description: Malformed body (JSON or multipart)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '409':
          description: Conflict
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: Unsupported media type (JSON operations take application/json)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault; nothing was kept: `storage-unwritable` (storage cannot be written),
            `database-locked` (database is locked), `database-missing` (database is missing), `database-unavailable`
            (database is unavailable); send again after `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '507':
          description: 'Insufficient storage; nothing was kept: `insufficient-storage` (insufficient storage);
            free space, then send again'
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
    get:
      tags:
      - parts
      summary: List Parts
      operationId: parts-list_parts
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: cursor
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          title: Cursor
      - name: limit
        in: query
        required: false
        schema:
          type: integer
          maximum: 500
          minimum: 1
          default: 50
          title: Limit
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/PartsPublic'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/parts/{part_id}:
    get:
      tags:
      - parts
      summary: Get Part
      operationId: parts-get_part
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: part_id
        in: path
        required: true
        schema:
          type: string
          title: Part Id
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/PartPublic'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/designs:
    post:
      tags:
      - designs
      summary: Create Design
      description: 'Store a nominal design J_max of a part. The design is parsed by core (422 naming the

        field as a JSON pointer when malformed) and checked for admissibility (Problem (1));

        posting identical content again answers 200 with the stored design.'
      operationId: designs-create_design
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/DesignCreate'
      responses:
        '201':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/DesignPublic'
        '400':
          description: Malformed body (JSON or multipart)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: Unsupported media type (JSON operations take application/json)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '200':
          description: The same design was already stored
        '503':
          description: 'Storage fault; nothing was kept: `storage-unwritable` (storage cannot be written),
            `database-locked` (database is locked), `database-missing` (database is missing), `database-unavailable`
            (database is unavailable); send again after `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '507':
          description: 'Insufficient storage; nothing was kept: `insufficient-storage` (insufficient storage);
            free space, then send again'
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
    get:
      tags:
      - designs
      summary: List Designs
      operationId: designs-list_designs
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: part_id
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          title: Part Id
      - name: cursor
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          title: Cursor
      - name: limit
        in: query
        required: false
        schema:
          type: integer
          maximum: 500
          minimum: 1
          default: 50
          title: Limit
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/DesignsPublic'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/designs/{design_id}:
    get:
      tags:
      - designs
      summary: Get Design
      operationId: designs-get_design
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: design_id
        in: path
        required: true
        schema:
          type: string
          title: Design Id
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/DesignPublic'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/design-syntheses:
    post:
      tags:
      - designs
      summary: Create Synthesis
      description: 'Synthesize the maximal admissible jaw design J_max of a part (core.mechanics.synthesis):

        every returned design is admissible with its contacts identified, and comes with its

        tolerance class summary. Parts above `JAWQC_SYNTHESIS_SYNC_MAX_VERTICES` vertices run as a

        job. 422 `design-invalid` names the malformed field of the part document; 422

        `no-admissible-jaw` names the requirement no candidate design meets.'
      operationId: designs-create_synthesis
      requestBody:
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/DesignSynthesisCreate'
        required: true
      responses:
        '201':
          description: Synthesized in the request
          headers:
            Location:
              description: /v1/design-syntheses/{id}
              schema:
                type: string
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/DesignSynthesisPublic'
        '400':
          description: Malformed body (JSON or multipart)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: Unsupported media type (JSON operations take application/json)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '202':
          description: Accepted as a job; `Location` is the job status resource
          headers:
            Location:
              description: /v1/jobs/{id}
              schema:
                type: string
            Content-Location:
              description: /v1/design-syntheses/{id}
              schema:
                type: string
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/DesignSynthesisPublic'
        '503':
          description: 'Storage fault; nothing was kept: `storage-unwritable` (storage cannot be written),
            `database-locked` (database is locked), `database-missing` (database is missing), `database-unavailable`
            (database is unavailable); send again after `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '507':
          description: 'Insufficient storage; nothing was kept: `insufficient-storage` (insufficient storage);
            free space, then send again'
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
  /v1/design-syntheses/{synthesis_id}:
    get:
      tags:
      - designs
      summary: Get Synthesis
      description: 'A synthesis: its state (queued, running, completed, failed), the design when found,
        or

        the problem (e.g. `no-admissible-jaw`).'
      operationId: designs-get_synthesis
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: synthesis_id
        in: path
        required: true
        schema:
          type: string
          title: Synthesis Id
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/DesignSynthesisPublic'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/tolerance-classes:
    post:
      tags:
      - tolerance-classes
      summary: Create Tolerance Class
      description: 'Compute the tolerance class [J_min, J_max] of a stored design (core.mechanics.tolerance_class).

        A class is identified by its content hash (``revision``) and never changes; computing the

        same class again answers 200 with the stored revision.'
      operationId: tolerance-classes-create_tolerance_class
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/ToleranceClassCreate'
      responses:
        '201':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ToleranceClassPublic'
        '400':
          description: Malformed body (JSON or multipart)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: Unsupported media type (JSON operations take application/json)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '200':
          description: This class revision was already stored
        '503':
          description: 'Storage fault; nothing was kept: `storage-unwritable` (storage cannot be written),
            `database-locked` (database is locked), `database-missing` (database is missing), `database-unavailable`
            (database is unavailable); send again after `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '507':
          description: 'Insufficient storage; nothing was kept: `insufficient-storage` (insufficient storage);
            free space, then send again'
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
    get:
      tags:
      - tolerance-classes
      summary: List Tolerance Classes
      operationId: tolerance-classes-list_tolerance_classes
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: design_id
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          title: Design Id
      - name: part_id
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          title: Part Id
      - name: cursor
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          title: Cursor
      - name: limit
        in: query
        required: false
        schema:
          type: integer
          maximum: 500
          minimum: 1
          default: 50
          title: Limit
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ToleranceClassesPublic'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/tolerance-classes/{revision}:
    get:
      tags:
      - tolerance-classes
      summary: Get Tolerance Class
      operationId: tolerance-classes-get_tolerance_class
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: revision
        in: path
        required: true
        schema:
          type: string
          title: Revision
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ToleranceClassPublic'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/tolerance-classes/{revision}/supersession:
    get:
      tags:
      - tolerance-classes
      summary: Get Supersession
      description: 'A revision superseded by a later mechanics version (``jawqc classes verify`` or the

        re-check at service start): its replacement with both lambda_max, and the inspections

        judged against it. 404 when the revision does not exist or is not superseded.'
      operationId: tolerance-classes-get_supersession
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: revision
        in: path
        required: true
        schema:
          type: string
          title: Revision
      - name: limit
        in: query
        required: false
        schema:
          type: integer
          maximum: 5000
          minimum: 1
          default: 500
          title: Limit
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/SupersessionPublic'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/tolerance-classes/{revision}/toppling-graph.svg:
    get:
      tags:
      - tolerance-classes
      summary: Get Toppling Graph
      description: The toppling graph of J_max (MECHANICS.md; rendered by service.figures).
      operationId: tolerance-classes-get_toppling_graph
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: revision
        in: path
        required: true
        schema:
          type: string
          title: Revision
      responses:
        '200':
          description: SVG picture
          content:
            image/svg+xml:
              schema:
                type: string
                format: binary
            application/octet-stream:
              schema:
                type: string
                format: binary
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/tolerance-classes/{revision}/figure.svg:
    get:
      tags:
      - tolerance-classes
      summary: Get Class Figure
      description: J_max and J_min of the class with the part at final grasp.
      operationId: tolerance-classes-get_class_figure
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: revision
        in: path
        required: true
        schema:
          type: string
          title: Revision
      responses:
        '200':
          description: SVG picture
          content:
            image/svg+xml:
              schema:
                type: string
                format: binary
            application/octet-stream:
              schema:
                type: string
                format: binary
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/admissibility-checks:
    post:
      tags:
      - admissibility
      summary: Check Admissibility
      description: 'Run Problem (1) on a design document or a stored design; nothing is stored.

        Answers the core.mechanics.admissibility result tree (``admissible``, ``failures``, per-condition

        details). A design that is not admissible is a completed check (200), not an error.'
      operationId: admissibility-check_admissibility
      requestBody:
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/AdmissibilityRequest'
        required: true
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                additionalProperties: true
                type: object
                title: Response Admissibility-Check Admissibility
        '400':
          description: Malformed body (JSON or multipart)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: Unsupported media type (JSON operations take application/json)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
  /v1/inspections:
    post:
      tags:
      - inspections
      summary: Create Inspection
      description: 'Upload one scan for inspection against a tolerance class.


        Metadata comes as multipart form fields or query parameters (form wins). Scans with at

        most the synchronous threshold of points are answered 201 with the verdict; larger ones

        202 with `Location: /v1/jobs/{id}`. With `Idempotency-Key`, a retry of the same request

        answers the original inspection (header `Idempotency-Replayed: true`); the same key with

        another scan or metadata answers 422 `idempotency-key-mismatch`.'
      operationId: inspections-create_inspection
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: class_revision
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          description: Tolerance-class revision
          title: Class Revision
        description: Tolerance-class revision
      - name: side
        in: query
        required: false
        schema:
          anyOf:
          - enum:
            - right
            - left
            type: string
          - type: 'null'
          description: Jaw side scanned
          title: Side
        description: Jaw side scanned
      - name: serial
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          description: Serial number of the jaw
          title: Serial
        description: Serial number of the jaw
      - name: station
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          description: QC station
          title: Station
        description: QC station
      - name: operator
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          description: Operator
          title: Operator
        description: Operator
      - name: lot
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          description: Production lot
          title: Lot
        description: Production lot
      - name: format
        in: query
        required: false
        schema:
          anyOf:
          - enum:
            - ply
            - pcd
            - xyz
            - pts
            - stl
            - obj
            - e57
            type: string
          - type: 'null'
          description: Scan format
          title: Format
        description: Scan format
      - name: scan_index
        in: query
        required: false
        schema:
          anyOf:
          - type: integer
            maximum: 1000000
            minimum: 0
          - type: 'null'
          description: 'E57: inspect only this scan (0-based); default all, merged by pose'
          title: Scan Index
        description: 'E57: inspect only this scan (0-based); default all, merged by pose'
      - name: alignment
        in: query
        required: false
        schema:
          anyOf:
          - enum:
            - datum
            - best-fit
            - fixture
            type: string
          - type: 'null'
          description: 'datum (default: datum faces, then the fallbacks), best-fit or fixture'
          title: Alignment
        description: 'datum (default: datum faces, then the fallbacks), best-fit or fixture'
      - name: idempotency-key
        in: header
        required: false
        schema:
          anyOf:
          - type: string
            maxLength: 255
          - type: 'null'
          description: 'Retry-safe key: the same key never makes a second inspection'
          title: Idempotency-Key
        description: 'Retry-safe key: the same key never makes a second inspection'
      responses:
        '201':
          description: 'Inspected in this request (or replayed): `state` completed or rejected'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/InspectionPublic'
          headers:
            Location:
              description: /v1/inspections/{id}
              schema:
                type: string
            Idempotency-Replayed:
              description: '`true` when this answers a retry with the same Idempotency-Key'
              schema:
                type: string
                enum:
                - 'true'
        '400':
          description: Malformed body (JSON or multipart)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '413':
          description: Upload larger than the configured cap
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: Unsupported media type (JSON operations take application/json)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '200':
          description: Idempotent replay of a finished asynchronous inspection
          headers:
            Location:
              description: /v1/inspections/{id}
              schema:
                type: string
            Idempotency-Replayed:
              description: '`true` when this answers a retry with the same Idempotency-Key'
              schema:
                type: string
                enum:
                - 'true'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/InspectionPublic'
        '202':
          description: Accepted as a job; `Location` is the job status resource
          headers:
            Location:
              description: /v1/jobs/{id}
              schema:
                type: string
            Content-Location:
              description: /v1/inspections/{id}
              schema:
                type: string
            Retry-After:
              description: seconds before polling
              schema:
                type: integer
            Idempotency-Replayed:
              description: '`true` when this answers a retry with the same Idempotency-Key'
              schema:
                type: string
                enum:
                - 'true'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/InspectionPublic'
        '503':
          description: 'Storage fault; nothing was kept: `storage-unwritable` (storage cannot be written),
            `database-locked` (database is locked), `database-missing` (database is missing), `database-unavailable`
            (database is unavailable); send again after `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '507':
          description: 'Insufficient storage; nothing was kept: `insufficient-storage` (insufficient storage);
            free space, then send again'
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
      requestBody:
        required: true
        description: 'The scan: a multipart form (file part `scan` plus metadata fields) or the raw file
          as the body with the metadata as query parameters. A raw body may be sent as `application/octet-stream`
          or as any of `application/sla`, `application/x-pcd`, `application/x-ply`, `model/e57`, `model/obj`,
          `model/stl`, `text/plain` (`x-jawqc-raw-media-types`); the format then comes from `format`,
          the media type or the file name.'
        x-jawqc-raw-media-types:
        - application/octet-stream
        - application/sla
        - application/x-pcd
        - application/x-ply
        - model/e57
        - model/obj
        - model/stl
        - text/plain
        content:
          multipart/form-data:
            schema:
              type: object
              required:
              - scan
              - class_revision
              - side
              properties:
                scan:
                  type: string
                  format: binary
                  description: scan file (ply, pcd, xyz, pts, stl, obj, e57)
                class_revision:
                  type: string
                side:
                  type: string
                  enum:
                  - right
                  - left
                serial:
                  type: string
                station:
                  type: string
                operator:
                  type: string
                lot:
                  type: string
                format:
                  type: string
                  enum:
                  - ply
                  - pcd
                  - xyz
                  - pts
                  - stl
                  - obj
                  - e57
                scan_index:
                  type: integer
                  minimum: 0
                  maximum: 1000000
                alignment:
                  type: string
                  enum:
                  - datum
                  - best-fit
                  - fixture
          application/octet-stream:
            schema:
              type: string
              format: binary
    get:
      tags:
      - inspections
      summary: List Inspections
      description: Inspections, newest first, filtered; follow `next_cursor` for the next page.
      operationId: inspections-list_inspections
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: class_revision
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          title: Class Revision
      - name: serial
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          title: Serial
      - name: station
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          title: Station
      - name: lot
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          title: Lot
      - name: verdict
        in: query
        required: false
        schema:
          anyOf:
          - $ref: '#/components/schemas/InspectionVerdict'
          - type: 'null'
          title: Verdict
      - name: state
        in: query
        required: false
        schema:
          anyOf:
          - enum:
            - queued
            - running
            - completed
            - rejected
            type: string
          - type: 'null'
          title: State
      - name: created_after
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          description: Inclusive, ISO 8601 (UTC if no offset)
          title: Created After
        description: Inclusive, ISO 8601 (UTC if no offset)
      - name: created_before
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          description: Exclusive, ISO 8601 (UTC if no offset)
          title: Created Before
        description: Exclusive, ISO 8601 (UTC if no offset)
      - name: cursor
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          title: Cursor
      - name: limit
        in: query
        required: false
        schema:
          type: integer
          maximum: 500
          minimum: 1
          default: 50
          title: Limit
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/InspectionsPublic'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/inspections/{inspection_id}:
    get:
      tags:
      - inspections
      summary: Get Inspection
      operationId: inspections-get_inspection
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: inspection_id
        in: path
        required: true
        schema:
          type: string
          title: Inspection Id
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/InspectionPublic'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/inspections/{inspection_id}/scan:
    get:
      tags:
      - inspections
      summary: Download Scan
      description: The stored raw scan, byte for byte as uploaded (`Digest`-style sha256 in `ETag`).
      operationId: inspections-download_scan
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: inspection_id
        in: path
        required: true
        schema:
          type: string
          title: Inspection Id
      responses:
        '200':
          description: The raw scan as uploaded
          content:
            application/octet-stream: {}
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/inspections/{inspection_id}/overlay.svg:
    get:
      tags:
      - inspections
      summary: Get Overlay
      description: The measured jaw profile over J_min/J_max with the verdict (409 until completed).
      operationId: inspections-get_overlay
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: inspection_id
        in: path
        required: true
        schema:
          type: string
          title: Inspection Id
      responses:
        '200':
          description: Overlay picture
          content:
            image/svg+xml:
              schema:
                type: string
                format: binary
            application/octet-stream:
              schema:
                type: string
                format: binary
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '409':
          description: Conflict
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/inspections/{inspection_id}/report.pdf:
    get:
      tags:
      - inspections
      summary: Get Report Pdf
      description: The inspection's report as one-page A4 report with sign-off block (PDF) (409 until
        the inspection is completed).
      operationId: inspections-get_report_pdf
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: inspection_id
        in: path
        required: true
        schema:
          type: string
          title: Inspection Id
      responses:
        '200':
          description: one-page A4 report with sign-off block (PDF)
          content:
            application/pdf:
              schema:
                type: string
                format: binary
            application/octet-stream:
              schema:
                type: string
                format: binary
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '409':
          description: Conflict
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/inspections/{inspection_id}/report.csv:
    get:
      tags:
      - inspections
      summary: Get Report Csv
      description: The inspection's report as one row per characteristic (CSV, docs/formats.md) (409 until
        the inspection is completed).
      operationId: inspections-get_report_csv
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: inspection_id
        in: path
        required: true
        schema:
          type: string
          title: Inspection Id
      responses:
        '200':
          description: one row per characteristic (CSV, docs/formats.md)
          content:
            text/csv:
              schema:
                type: string
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '409':
          description: Conflict
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/inspections/{inspection_id}/report.qif:
    get:
      tags:
      - inspections
      summary: Get Report Qif
      description: The inspection's report as QIF 3.0 Results document (ISO 23952), valid against the
        official schema (409 until the inspection is completed).
      operationId: inspections-get_report_qif
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: inspection_id
        in: path
        required: true
        schema:
          type: string
          title: Inspection Id
      responses:
        '200':
          description: QIF 3.0 Results document (ISO 23952), valid against the official schema
          content:
            application/xml:
              schema:
                type: string
                format: binary
            application/octet-stream:
              schema:
                type: string
                format: binary
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '409':
          description: Conflict
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/batches:
    post:
      tags:
      - batches
      summary: Create Batch
      description: 'Upload a batch of scans with its manifest (or one zip) against one tolerance class.


        Manifest errors (unknown file, missing side or serial, a duplicate (serial, side), a scan

        with no manifest row) and archive refusals (too many entries, too many expanded bytes, a

        compression ratio above the cap, a nested archive, a symbolic link) answer 422 or 413 with

        `errors` naming each row or entry; nothing is kept. Otherwise 202: each item is an

        ordinary inspection queued for the job pool.'
      operationId: batches-create_batch
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: class_revision
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          description: Tolerance-class revision
          title: Class Revision
        description: Tolerance-class revision
      - name: idempotency-key
        in: header
        required: false
        schema:
          anyOf:
          - type: string
            maxLength: 255
          - type: 'null'
          description: 'Retry-safe key: a retry creates nothing new'
          title: Idempotency-Key
        description: 'Retry-safe key: a retry creates nothing new'
      responses:
        '202':
          description: 'Accepted: every item is an inspection job (or refused with its problem); `Location`
            is the batch'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/BatchPublic'
          headers:
            Location:
              description: /v1/batches/{id}
              schema:
                type: string
        '400':
          description: Malformed body (JSON or multipart)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '413':
          description: Upload larger than the configured cap
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: Unsupported media type (JSON operations take application/json)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '200':
          description: Idempotent replay of an accepted batch
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/BatchPublic'
        '503':
          description: 'Storage fault; nothing was kept: `storage-unwritable` (storage cannot be written),
            `database-locked` (database is locked), `database-missing` (database is missing), `database-unavailable`
            (database is unavailable); send again after `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '507':
          description: 'Insufficient storage; nothing was kept: `insufficient-storage` (insufficient storage);
            free space, then send again'
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
      requestBody:
        required: true
        description: 'multipart/form-data: `class_revision`, a `manifest` (CSV with a header row or JSON;
          columns file, side, serial, station, operator, lot: file, side, serial required) and several
          `scan` file parts named as in the manifest''s `file` column; or `class_revision` and one `archive`
          part (zip) holding the scans and `manifest.csv`.'
        content:
          multipart/form-data:
            schema:
              type: object
              required:
              - class_revision
              properties:
                class_revision:
                  type: string
                manifest:
                  type: string
                  format: binary
                  description: CSV or JSON manifest (file or text field)
                scan:
                  type: array
                  items:
                    type: string
                    format: binary
                  description: scan files (ply, pcd, xyz, pts, stl, obj, e57)
                archive:
                  type: string
                  format: binary
                  description: zip of the scans and manifest.csv
    get:
      tags:
      - batches
      summary: List Batches
      description: 'Batches, newest first (summaries: state, counts, progress); follow `next_cursor`.'
      operationId: batches-list_batches
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: class_revision
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          title: Class Revision
      - name: created_after
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          description: Inclusive, ISO 8601 (UTC if no offset)
          title: Created After
        description: Inclusive, ISO 8601 (UTC if no offset)
      - name: created_before
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          description: Exclusive, ISO 8601 (UTC if no offset)
          title: Created Before
        description: Exclusive, ISO 8601 (UTC if no offset)
      - name: cursor
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          title: Cursor
      - name: limit
        in: query
        required: false
        schema:
          type: integer
          maximum: 500
          minimum: 1
          default: 50
          title: Limit
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/BatchesPublic'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/batches/{batch_id}:
    get:
      tags:
      - batches
      summary: Get Batch
      description: 'State, counts by state and verdict, progress 0..1, and every item with its inspection

        link or its problem.'
      operationId: batches-get_batch
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: batch_id
        in: path
        required: true
        schema:
          type: string
          title: Batch Id
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/BatchPublic'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/batches/{batch_id}/report.csv:
    get:
      tags:
      - batches
      summary: Get Batch Report Csv
      description: The batch report as one row per item (CSV, docs/formats.md) (items still running show
        so).
      operationId: batches-get_batch_report_csv
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: batch_id
        in: path
        required: true
        schema:
          type: string
          title: Batch Id
      responses:
        '200':
          description: one row per item (CSV, docs/formats.md)
          content:
            text/csv:
              schema:
                type: string
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/batches/{batch_id}/report.pdf:
    get:
      tags:
      - batches
      summary: Get Batch Report Pdf
      description: The batch report as summary with yield chart, failures with overlay thumbnails, one
        line per item (PDF) (items still running show so).
      operationId: batches-get_batch_report_pdf
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: batch_id
        in: path
        required: true
        schema:
          type: string
          title: Batch Id
      responses:
        '200':
          description: summary with yield chart, failures with overlay thumbnails, one line per item (PDF)
          content:
            application/pdf:
              schema:
                type: string
                format: binary
            application/octet-stream:
              schema:
                type: string
                format: binary
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/batches/{batch_id}/report.json:
    get:
      tags:
      - batches
      summary: Get Batch Report Json
      description: The batch report as the batch with every item's values and characteristics (JSON) (items
        still running show so).
      operationId: batches-get_batch_report_json
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: batch_id
        in: path
        required: true
        schema:
          type: string
          title: Batch Id
      responses:
        '200':
          description: the batch with every item's values and characteristics (JSON)
          content:
            application/json: {}
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/tolerance-classes/{revision}/spc.json:
    get:
      tags:
      - spc
      summary: Get Class Spc Json
      description: 'SPC of one tolerance-class revision: statistics, yields, formulas (JSON; `points=true`
        adds every value).'
      operationId: spc-get_class_spc_json
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: revision
        in: path
        required: true
        schema:
          type: string
          title: Revision
      - name: created_after
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          description: Inclusive, ISO 8601 (UTC if no offset)
          title: Created After
        description: Inclusive, ISO 8601 (UTC if no offset)
      - name: created_before
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          description: Exclusive, ISO 8601 (UTC if no offset)
          title: Created Before
        description: Exclusive, ISO 8601 (UTC if no offset)
      - name: station
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          description: Only inspections of this QC station
          title: Station
        description: Only inspections of this QC station
      - name: lot
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          description: Only inspections of this production lot
          title: Lot
        description: Only inspections of this production lot
      - name: points
        in: query
        required: false
        schema:
          type: boolean
          description: 'JSON: include every value'
          default: false
          title: Points
        description: 'JSON: include every value'
      responses:
        '200':
          description: statistics, yields, formulas (JSON; `points=true` adds every value)
          content:
            application/json: {}
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/designs/{design_id}/spc.json:
    get:
      tags:
      - spc
      summary: Get Design Spc Json
      description: 'SPC of every class revision of a design (a series and limits per revision): statistics,
        yields, formulas (JSON; `points=true` adds every value).'
      operationId: spc-get_design_spc_json
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: design_id
        in: path
        required: true
        schema:
          type: string
          title: Design Id
      - name: created_after
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          description: Inclusive, ISO 8601 (UTC if no offset)
          title: Created After
        description: Inclusive, ISO 8601 (UTC if no offset)
      - name: created_before
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          description: Exclusive, ISO 8601 (UTC if no offset)
          title: Created Before
        description: Exclusive, ISO 8601 (UTC if no offset)
      - name: station
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          description: Only inspections of this QC station
          title: Station
        description: Only inspections of this QC station
      - name: lot
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          description: Only inspections of this production lot
          title: Lot
        description: Only inspections of this production lot
      - name: points
        in: query
        required: false
        schema:
          type: boolean
          description: 'JSON: include every value'
          default: false
          title: Points
        description: 'JSON: include every value'
      responses:
        '200':
          description: statistics, yields, formulas (JSON; `points=true` adds every value)
          content:
            application/json: {}
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/tolerance-classes/{revision}/spc.csv:
    get:
      tags:
      - spc
      summary: Get Class Spc Csv
      description: 'SPC of one tolerance-class revision: one row per series: n, mean, s, min, max, indices,
        limits (CSV).'
      operationId: spc-get_class_spc_csv
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: revision
        in: path
        required: true
        schema:
          type: string
          title: Revision
      - name: created_after
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          description: Inclusive, ISO 8601 (UTC if no offset)
          title: Created After
        description: Inclusive, ISO 8601 (UTC if no offset)
      - name: created_before
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          description: Exclusive, ISO 8601 (UTC if no offset)
          title: Created Before
        description: Exclusive, ISO 8601 (UTC if no offset)
      - name: station
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          description: Only inspections of this QC station
          title: Station
        description: Only inspections of this QC station
      - name: lot
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          description: Only inspections of this production lot
          title: Lot
        description: Only inspections of this production lot
      - name: points
        in: query
        required: false
        schema:
          type: boolean
          description: 'JSON: include every value'
          default: false
          title: Points
        description: 'JSON: include every value'
      responses:
        '200':
          description: 'one row per series: n, mean, s, min, max, indices, limits (CSV)'
          content:
            text/csv:
              schema:
                type: string
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/designs/{design_id}/spc.csv:
    get:
      tags:
      - spc
      summary: Get Design Spc Csv
      description: 'SPC of every class revision of a design (a series and limits per revision): one row
        per series: n, mean, s, min, max, indices, limits (CSV).'
      operationId: spc-get_design_spc_csv
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: design_id
        in: path
        required: true
        schema:
          type: string
          title: Design Id
      - name: created_after
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          description: Inclusive, ISO 8601 (UTC if no offset)
          title: Created After
        description: Inclusive, ISO 8601 (UTC if no offset)
      - name: created_before
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          description: Exclusive, ISO 8601 (UTC if no offset)
          title: Created Before
        description: Exclusive, ISO 8601 (UTC if no offset)
      - name: station
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          description: Only inspections of this QC station
          title: Station
        description: Only inspections of this QC station
      - name: lot
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          description: Only inspections of this production lot
          title: Lot
        description: Only inspections of this production lot
      - name: points
        in: query
        required: false
        schema:
          type: boolean
          description: 'JSON: include every value'
          default: false
          title: Points
        description: 'JSON: include every value'
      responses:
        '200':
          description: 'one row per series: n, mean, s, min, max, indices, limits (CSV)'
          content:
            text/csv:
              schema:
                type: string
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/tolerance-classes/{revision}/spc.pdf:
    get:
      tags:
      - spc
      summary: Get Class Spc Pdf
      description: 'SPC of one tolerance-class revision: yields, capability table, run charts and I-MR
        charts (PDF).'
      operationId: spc-get_class_spc_pdf
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: revision
        in: path
        required: true
        schema:
          type: string
          title: Revision
      - name: created_after
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          description: Inclusive, ISO 8601 (UTC if no offset)
          title: Created After
        description: Inclusive, ISO 8601 (UTC if no offset)
      - name: created_before
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          description: Exclusive, ISO 8601 (UTC if no offset)
          title: Created Before
        description: Exclusive, ISO 8601 (UTC if no offset)
      - name: station
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          description: Only inspections of this QC station
          title: Station
        description: Only inspections of this QC station
      - name: lot
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          description: Only inspections of this production lot
          title: Lot
        description: Only inspections of this production lot
      - name: points
        in: query
        required: false
        schema:
          type: boolean
          description: 'JSON: include every value'
          default: false
          title: Points
        description: 'JSON: include every value'
      responses:
        '200':
          description: yields, capability table, run charts and I-MR charts (PDF)
          content:
            application/pdf:
              schema:
                type: string
                format: binary
            application/octet-stream:
              schema:
                type: string
                format: binary
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/designs/{design_id}/spc.pdf:
    get:
      tags:
      - spc
      summary: Get Design Spc Pdf
      description: 'SPC of every class revision of a design (a series and limits per revision): yields,
        capability table, run charts and I-MR charts (PDF).'
      operationId: spc-get_design_spc_pdf
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: design_id
        in: path
        required: true
        schema:
          type: string
          title: Design Id
      - name: created_after
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          description: Inclusive, ISO 8601 (UTC if no offset)
          title: Created After
        description: Inclusive, ISO 8601 (UTC if no offset)
      - name: created_before
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          description: Exclusive, ISO 8601 (UTC if no offset)
          title: Created Before
        description: Exclusive, ISO 8601 (UTC if no offset)
      - name: station
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          description: Only inspections of this QC station
          title: Station
        description: Only inspections of this QC station
      - name: lot
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          description: Only inspections of this production lot
          title: Lot
        description: Only inspections of this production lot
      - name: points
        in: query
        required: false
        schema:
          type: boolean
          description: 'JSON: include every value'
          default: false
          title: Points
        description: 'JSON: include every value'
      responses:
        '200':
          description: yields, capability table, run charts and I-MR charts (PDF)
          content:
            application/pdf:
              schema:
                type: string
                format: binary
            application/octet-stream:
              schema:
                type: string
                format: binary
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/jobs/{job_id}:
    get:
      tags:
      - jobs
      summary: Get Job
      description: State and progress (0..1, with the current stage) of a job; `links.inspection` has
        the result.
      operationId: jobs-get_job
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: job_id
        in: path
        required: true
        schema:
          type: string
          title: Job Id
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/JobPublic'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/jobs:
    get:
      tags:
      - jobs
      summary: List Jobs
      description: 'Most recent jobs, optionally by state (the queue: `state=queued`).'
      operationId: jobs-list_jobs
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: state
        in: query
        required: false
        schema:
          anyOf:
          - enum:
            - queued
            - running
            - succeeded
            - failed
            type: string
          - type: 'null'
          title: State
      - name: limit
        in: query
        required: false
        schema:
          type: integer
          maximum: 500
          minimum: 1
          default: 50
          title: Limit
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                type: array
                items:
                  $ref: '#/components/schemas/JobPublic'
                title: Response Jobs-List Jobs
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/stations:
    post:
      tags:
      - stations
      summary: Create Station
      description: 'Register a station (the name is unique: 409 when taken). From now on uploads naming
        it

        are inspected with its scanner sigma and registration error.'
      operationId: stations-create_station
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/StationCreate'
      responses:
        '201':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/StationPublic'
        '400':
          description: Malformed body (JSON or multipart)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '409':
          description: Conflict
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: Unsupported media type (JSON operations take application/json)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault; nothing was kept: `storage-unwritable` (storage cannot be written),
            `database-locked` (database is locked), `database-missing` (database is missing), `database-unavailable`
            (database is unavailable); send again after `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '507':
          description: 'Insufficient storage; nothing was kept: `insufficient-storage` (insufficient storage);
            free space, then send again'
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
    get:
      tags:
      - stations
      summary: List Stations
      operationId: stations-list_stations
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: cursor
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          title: Cursor
      - name: limit
        in: query
        required: false
        schema:
          type: integer
          maximum: 500
          minimum: 1
          default: 50
          title: Limit
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/StationsPublic'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/stations/{station_id}:
    get:
      tags:
      - stations
      summary: Get Station
      operationId: stations-get_station
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: station_id
        in: path
        required: true
        schema:
          type: string
          title: Station Id
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/StationPublic'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
    patch:
      tags:
      - stations
      summary: Update Station
      description: 'Change the fields given (``null`` clears sigma, registration_error or fixture).

        Inspections already made keep the scanner values recorded in their result.'
      operationId: stations-update_station
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: station_id
        in: path
        required: true
        schema:
          type: string
          title: Station Id
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/StationUpdate'
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/StationPublic'
        '400':
          description: Malformed body (JSON or multipart)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '409':
          description: Conflict
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: Unsupported media type (JSON operations take application/json)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault; nothing was kept: `storage-unwritable` (storage cannot be written),
            `database-locked` (database is locked), `database-missing` (database is missing), `database-unavailable`
            (database is unavailable); send again after `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '507':
          description: 'Insufficient storage; nothing was kept: `insufficient-storage` (insufficient storage);
            free space, then send again'
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/api-keys:
    post:
      tags:
      - api-keys
      summary: Create Api Key
      description: 'Issue a key; with ``station`` (a registered station''s name) the key''s uploads are

        attributed to that station, and an upload naming another station is a 422.'
      operationId: api-keys-create_api_key
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/ApiKeyCreate'
      responses:
        '201':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ApiKeyCreated'
        '400':
          description: Malformed body (JSON or multipart)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: Unsupported media type (JSON operations take application/json)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault; nothing was kept: `storage-unwritable` (storage cannot be written),
            `database-locked` (database is locked), `database-missing` (database is missing), `database-unavailable`
            (database is unavailable); send again after `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '507':
          description: 'Insufficient storage; nothing was kept: `insufficient-storage` (insufficient storage);
            free space, then send again'
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
    get:
      tags:
      - api-keys
      summary: List Api Keys
      operationId: api-keys-list_api_keys
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: cursor
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          title: Cursor
      - name: limit
        in: query
        required: false
        schema:
          type: integer
          maximum: 500
          minimum: 1
          default: 50
          title: Limit
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ApiKeysPublic'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/api-keys/{key_id}:
    delete:
      tags:
      - api-keys
      summary: Revoke Api Key
      description: 'Revoke a key (it stays listed with ``revoked_at``). Other server processes stop

        accepting it within their key cache time (``JAWQC_AUTH_CACHE_SECONDS``, at most 1 s).'
      operationId: api-keys-revoke_api_key
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: key_id
        in: path
        required: true
        schema:
          type: string
          title: Key Id
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ApiKeyPublic'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault; nothing was kept: `storage-unwritable` (storage cannot be written),
            `database-locked` (database is locked), `database-missing` (database is missing), `database-unavailable`
            (database is unavailable); send again after `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '507':
          description: 'Insufficient storage; nothing was kept: `insufficient-storage` (insufficient storage);
            free space, then send again'
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/webhooks:
    post:
      tags:
      - webhooks
      summary: Create Webhook
      description: Register an MES endpoint. The answer carries the signing `secret` (`whsec_…`) once.
      operationId: webhooks-create_webhook
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/WebhookCreate'
      responses:
        '201':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/WebhookCreated'
        '400':
          description: Malformed body (JSON or multipart)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: Unsupported media type (JSON operations take application/json)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault; nothing was kept: `storage-unwritable` (storage cannot be written),
            `database-locked` (database is locked), `database-missing` (database is missing), `database-unavailable`
            (database is unavailable); send again after `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '507':
          description: 'Insufficient storage; nothing was kept: `insufficient-storage` (insufficient storage);
            free space, then send again'
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
    get:
      tags:
      - webhooks
      summary: List Webhooks
      operationId: webhooks-list_webhooks
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: cursor
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          title: Cursor
      - name: limit
        in: query
        required: false
        schema:
          type: integer
          maximum: 500
          minimum: 1
          default: 50
          title: Limit
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/WebhooksPublic'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/webhooks/{webhook_id}:
    get:
      tags:
      - webhooks
      summary: Get Webhook
      operationId: webhooks-get_webhook
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: webhook_id
        in: path
        required: true
        schema:
          type: string
          title: Webhook Id
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/WebhookPublic'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
    patch:
      tags:
      - webhooks
      summary: Update Webhook
      description: Change the URL, events, description, or `enabled` (disabling fails pending deliveries).
      operationId: webhooks-update_webhook
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: webhook_id
        in: path
        required: true
        schema:
          type: string
          title: Webhook Id
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/WebhookUpdate'
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/WebhookPublic'
        '400':
          description: Malformed body (JSON or multipart)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: Unsupported media type (JSON operations take application/json)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault; nothing was kept: `storage-unwritable` (storage cannot be written),
            `database-locked` (database is locked), `database-missing` (database is missing), `database-unavailable`
            (database is unavailable); send again after `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '507':
          description: 'Insufficient storage; nothing was kept: `insufficient-storage` (insufficient storage);
            free space, then send again'
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
    delete:
      tags:
      - webhooks
      summary: Delete Webhook
      description: Remove the endpoint and its delivery log; nothing more is sent to it.
      operationId: webhooks-delete_webhook
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: webhook_id
        in: path
        required: true
        schema:
          type: string
          title: Webhook Id
      responses:
        '204':
          description: Successful Response
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault; nothing was kept: `storage-unwritable` (storage cannot be written),
            `database-locked` (database is locked), `database-missing` (database is missing), `database-unavailable`
            (database is unavailable); send again after `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '507':
          description: 'Insufficient storage; nothing was kept: `insufficient-storage` (insufficient storage);
            free space, then send again'
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/webhooks/{webhook_id}/deliveries:
    get:
      tags:
      - webhooks
      summary: List Deliveries
      description: 'Deliveries newest first, each with its attempts (status code, latency, error) and,

        while pending, the next retry.'
      operationId: webhooks-list_deliveries
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: webhook_id
        in: path
        required: true
        schema:
          type: string
          title: Webhook Id
      - name: state
        in: query
        required: false
        schema:
          anyOf:
          - enum:
            - pending
            - delivered
            - failed
            type: string
          - type: 'null'
          title: State
      - name: cursor
        in: query
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          title: Cursor
      - name: limit
        in: query
        required: false
        schema:
          type: integer
          maximum: 500
          minimum: 1
          default: 50
          title: Limit
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/WebhookDeliveriesPublic'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/webhooks/{webhook_id}/deliveries/{delivery_id}:
    get:
      tags:
      - webhooks
      summary: Get Delivery
      operationId: webhooks-get_delivery
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: webhook_id
        in: path
        required: true
        schema:
          type: string
          title: Webhook Id
      - name: delivery_id
        in: path
        required: true
        schema:
          type: string
          title: Delivery Id
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/WebhookDeliveryPublic'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault: `database-missing` (database is missing), `database-unavailable`
            (database is unavailable), `storage-unwritable` (storage cannot be written); send again after
            `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/webhooks/{webhook_id}/deliveries/{delivery_id}/redeliver:
    post:
      tags:
      - webhooks
      summary: Redeliver
      description: 'Send the delivery again now (same `webhook-id`, a fresh retry horizon); 409 while
        the

        endpoint is disabled.'
      operationId: webhooks-redeliver
      security:
      - APIKeyHeader: []
      - HTTPBearer: []
      parameters:
      - name: webhook_id
        in: path
        required: true
        schema:
          type: string
          title: Webhook Id
      - name: delivery_id
        in: path
        required: true
        schema:
          type: string
          title: Delivery Id
      responses:
        '202':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/WebhookDeliveryPublic'
        '401':
          description: Missing or unknown API key
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '403':
          description: The key's role is too low
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such resource
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '409':
          description: Conflict
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Validation failed or the input was refused (the `type` says why)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: Rate limit of the key or client exhausted (`Retry-After` says when to retry)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'Storage fault; nothing was kept: `storage-unwritable` (storage cannot be written),
            `database-locked` (database is locked), `database-missing` (database is missing), `database-unavailable`
            (database is unavailable); send again after `Retry-After` seconds'
          headers:
            Retry-After:
              description: seconds after which the request may be sent again
              schema:
                type: integer
                minimum: 1
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '507':
          description: 'Insufficient storage; nothing was kept: `insufficient-storage` (insufficient storage);
            free space, then send again'
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
components:
  schemas:
    AdmissibilityRequest:
      properties:
        design:
          anyOf:
          - additionalProperties: true
            type: object
          - type: 'null'
          title: Design
        design_id:
          anyOf:
          - type: string
          - type: 'null'
          title: Design Id
      additionalProperties: false
      type: object
      title: AdmissibilityRequest
      description: Exactly one of ``design`` (a design document) or ``design_id`` (a stored design).
    AffectedInspection:
      properties:
        id:
          type: string
          title: Id
        serial:
          anyOf:
          - type: string
          - type: 'null'
          title: Serial
        side:
          type: string
          title: Side
        verdict:
          anyOf:
          - type: string
          - type: 'null'
          title: Verdict
        created_at:
          type: string
          format: date-time
          title: Created At
      type: object
      required:
      - id
      - serial
      - side
      - verdict
      - created_at
      title: AffectedInspection
    ApiKeyCreate:
      properties:
        name:
          type: string
          maxLength: 200
          minLength: 1
          title: Name
        role:
          type: string
          enum:
          - operator
          - engineer
          - admin
          title: Role
        station:
          anyOf:
          - type: string
            maxLength: 200
            minLength: 1
          - type: 'null'
          title: Station
          description: 'A registered station''s name: the key''s uploads are attributed to it, and an
            upload naming another station is refused (422).'
      additionalProperties: false
      type: object
      required:
      - name
      - role
      title: ApiKeyCreate
    ApiKeyCreated:
      properties:
        id:
          type: string
          title: Id
        name:
          type: string
          title: Name
        role:
          type: string
          title: Role
        prefix:
          type: string
          title: Prefix
        created_at:
          type: string
          format: date-time
          title: Created At
        revoked_at:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          title: Revoked At
        station:
          anyOf:
          - type: string
          - type: 'null'
          title: Station
          description: the station the key is bound to
        key:
          type: string
          title: Key
          description: The secret; shown once, stored only as a hash.
      type: object
      required:
      - id
      - name
      - role
      - prefix
      - created_at
      - revoked_at
      - station
      - key
      title: ApiKeyCreated
    ApiKeyPublic:
      properties:
        id:
          type: string
          title: Id
        name:
          type: string
          title: Name
        role:
          type: string
          title: Role
        prefix:
          type: string
          title: Prefix
        created_at:
          type: string
          format: date-time
          title: Created At
        revoked_at:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          title: Revoked At
        station:
          anyOf:
          - type: string
          - type: 'null'
          title: Station
          description: the station the key is bound to
      type: object
      required:
      - id
      - name
      - role
      - prefix
      - created_at
      - revoked_at
      - station
      title: ApiKeyPublic
    ApiKeysPublic:
      properties:
        data:
          items:
            $ref: '#/components/schemas/ApiKeyPublic'
          type: array
          title: Data
        count:
          type: integer
          title: Count
        next_cursor:
          anyOf:
          - type: string
          - type: 'null'
          title: Next Cursor
      type: object
      required:
      - data
      - count
      title: ApiKeysPublic
    BatchCounts:
      properties:
        by_state:
          additionalProperties:
            type: integer
          type: object
          title: By State
          description: queued, running, completed, rejected, refused (every key present)
        by_verdict:
          additionalProperties:
            type: integer
          type: object
          title: By Verdict
          description: pass, fail, inconclusive (every key present)
      type: object
      required:
      - by_state
      - by_verdict
      title: BatchCounts
      description: 'Items by state (``refused``: the scan was not accepted, e.g. unreadable) and by verdict.'
    BatchItemPublic:
      properties:
        position:
          type: integer
          title: Position
          description: 0-based manifest row (the manifest's row is position + 1)
        file:
          type: string
          title: File
        side:
          type: string
          enum:
          - right
          - left
          title: Side
        serial:
          type: string
          title: Serial
        station:
          anyOf:
          - type: string
          - type: 'null'
          title: Station
        operator:
          anyOf:
          - type: string
          - type: 'null'
          title: Operator
        lot:
          anyOf:
          - type: string
          - type: 'null'
          title: Lot
        inspection_id:
          anyOf:
          - type: string
          - type: 'null'
          title: Inspection Id
        state:
          anyOf:
          - type: string
            enum:
            - queued
            - running
            - completed
            - rejected
          - type: string
            const: refused
          - type: 'null'
          title: State
        verdict:
          anyOf:
          - $ref: '#/components/schemas/InspectionVerdict'
          - type: 'null'
        progress:
          type: number
          maximum: 1.0
          minimum: 0.0
          title: Progress
        problem:
          anyOf:
          - additionalProperties: true
            type: object
          - type: 'null'
          title: Problem
          description: Why the scan was refused, or the inspection's problem when rejected
        links:
          additionalProperties:
            type: string
          type: object
          title: Links
      type: object
      required:
      - position
      - file
      - side
      - serial
      - station
      - operator
      - lot
      - inspection_id
      - state
      - verdict
      - progress
      - problem
      - links
      title: BatchItemPublic
    BatchLinks:
      properties:
        self:
          type: string
          title: Self
        report_csv:
          type: string
          title: Report Csv
        report_pdf:
          type: string
          title: Report Pdf
        report_json:
          type: string
          title: Report Json
        tolerance_class:
          type: string
          title: Tolerance Class
      type: object
      required:
      - self
      - report_csv
      - report_pdf
      - report_json
      - tolerance_class
      title: BatchLinks
    BatchPublic:
      properties:
        id:
          type: string
          title: Id
        class_revision:
          type: string
          title: Class Revision
        state:
          type: string
          enum:
          - accepting
          - running
          - completed
          title: State
        source:
          type: string
          enum:
          - multipart
          - archive
          title: Source
        n_items:
          type: integer
          title: N Items
        progress:
          type: number
          maximum: 1.0
          minimum: 0.0
          title: Progress
          description: Share of items finished (0..1)
        counts:
          $ref: '#/components/schemas/BatchCounts'
        created_at:
          type: string
          format: date-time
          title: Created At
        accepted_at:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          title: Accepted At
        completed_at:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          title: Completed At
          description: When the last item finished (the batch.completed event's time)
        links:
          $ref: '#/components/schemas/BatchLinks'
        items:
          items:
            $ref: '#/components/schemas/BatchItemPublic'
          type: array
          title: Items
      type: object
      required:
      - id
      - class_revision
      - state
      - source
      - n_items
      - progress
      - counts
      - created_at
      - accepted_at
      - completed_at
      - links
      - items
      title: BatchPublic
    BatchSummary:
      properties:
        id:
          type: string
          title: Id
        class_revision:
          type: string
          title: Class Revision
        state:
          type: string
          enum:
          - accepting
          - running
          - completed
          title: State
        source:
          type: string
          enum:
          - multipart
          - archive
          title: Source
        n_items:
          type: integer
          title: N Items
        progress:
          type: number
          maximum: 1.0
          minimum: 0.0
          title: Progress
          description: Share of items finished (0..1)
        counts:
          $ref: '#/components/schemas/BatchCounts'
        created_at:
          type: string
          format: date-time
          title: Created At
        accepted_at:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          title: Accepted At
        completed_at:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          title: Completed At
          description: When the last item finished (the batch.completed event's time)
        links:
          $ref: '#/components/schemas/BatchLinks'
      type: object
      required:
      - id
      - class_revision
      - state
      - source
      - n_items
      - progress
      - counts
      - created_at
      - accepted_at
      - completed_at
      - links
      title: BatchSummary
    BatchesPublic:
      properties:
        data:
          items:
            $ref: '#/components/schemas/BatchSummary'
          type: array
          title: Data
        count:
          type: integer
          title: Count
        next_cursor:
          anyOf:
          - type: string
          - type: 'null'
          title: Next Cursor
      type: object
      required:
      - data
      - count
      title: BatchesPublic
    BestFitRecord:
      properties:
        n_points:
          type: integer
          title: N Points
          description: voxel points on the non-functional faces used
        rms:
          type: number
          title: Rms
          description: residual, mm
        faces:
          items:
            type: string
          type: array
          title: Faces
          description: the non-functional profile lines the points lie on
      type: object
      required:
      - n_points
      - rms
      - faces
      title: BestFitRecord
      description: The best fit on the non-functional faces (alignment `best-fit`).
    BudgetComponent:
      properties:
        component:
          type: string
          title: Component
          description: '`fit`, `alignment`, `registration`, `sampling`, ...'
        u:
          type: number
          title: U
          description: 'standard uncertainty, mm (for `type` bias: the bias)'
        type:
          type: string
          enum:
          - standard
          - bias
          title: Type
          description: '`standard`: combined in quadrature, times k; `bias`: an uncorrected systematic
            effect added to U linearly'
        note:
          type: string
          title: Note
          description: what it is and where its number comes from
      type: object
      required:
      - component
      - u
      - type
      - note
      title: BudgetComponent
      description: One component of a characteristic's uncertainty budget (docs/inspection.md §5).
    CharacteristicDetails:
      properties:
        point:
          items:
            type: number
          type: array
          maxItems: 2
          minItems: 2
          title: Point
          description: 'lambda/vertex/defect: the measured point [x, z], W mm'
        vertex_method:
          type: string
          title: Vertex Method
          description: 'lambda/vertex: `horizontal` (contact line ∩ horizontal), `corner` (two contact
            lines), `neighbours` (a contact face too short to fit: its neighbouring faces place the tip)'
        filter:
          type: string
          title: Filter
          description: 'profile: the filter and its cut-offs, in words'
        cutoff_mm:
          type: number
          title: Cutoff Mm
          description: 'profile: Gaussian filter cut-off along the profile, mm'
        section_cutoff_mm:
          type: number
          title: Section Cutoff Mm
          description: 'profile: the filter''s cut-off across sections, mm'
        end_trim_mm:
          type: number
          title: End Trim Mm
          description: 'profile: cut from both ends of the face, mm'
        evaluated_from:
          type: number
          title: Evaluated From
          description: 'profile: start of the evaluated length from p, mm'
        evaluated_to:
          type: number
          title: Evaluated To
          description: 'profile: end of the evaluated length from p, mm'
        evaluated_length:
          type: number
          title: Evaluated Length
          description: 'profile: the evaluated length, mm'
        at:
          items:
            type: number
          type: array
          maxItems: 2
          minItems: 2
          title: At
          description: 'profile: where the largest distance is, [x, z] W mm'
        at_y:
          type: number
          title: At Y
          description: 'profile: y of that point, mm'
        fit_offset:
          type: number
          title: Fit Offset
          description: 'profile: the fitted line''s offset from the nominal at mid-length, mm (+ outward)'
        fit_tilt_deg:
          type: number
          title: Fit Tilt Deg
          description: 'profile: the fitted line''s tilt against the nominal, °'
        fit_tilt_mm:
          type: number
          title: Fit Tilt Mm
          description: 'profile: its offset change over the evaluated length, mm'
        form:
          type: number
          title: Form
          description: 'profile: largest filtered distance from the fitted line, mm'
        n_points:
          type: integer
          title: N Points
          description: 'profile/defect: points evaluated / in the defect'
        outliers_dropped:
          type: integer
          title: Outliers Dropped
          description: 'profile: isolated off-surface points left out'
        n_defects:
          type: integer
          title: N Defects
          description: 'profile: local defects found on the face'
        kind:
          type: string
          title: Kind
          description: 'defect: `burr` or `dent or chip`'
        min_defect_mm:
          type: number
          title: Min Defect Mm
          description: 'defect: the class''s minimum defect size, mm'
        y:
          type: number
          title: Y
          description: 'defect: y of its peak, mm'
        t:
          type: number
          title: T
          description: 'defect: distance of its peak from the face''s p end, mm'
        height:
          type: number
          title: Height
          description: 'defect: filtered height above (+) / below (-) the face, mm'
        deviation:
          type: number
          title: Deviation
          description: 'defect: its peak distance from the nominal line, mm'
        length:
          type: number
          title: Length
          description: 'defect: extent along the profile, mm'
        width:
          type: number
          title: Width
          description: 'defect: extent across the profile (along y), mm'
        area:
          type: number
          title: Area
          description: 'defect: area, mm²'
      type: object
      title: CharacteristicDetails
      description: What a characteristic's value was measured from (keys by kind; docs/formats.md).
    CharacteristicKind:
      type: string
      enum:
      - lambda
      - vertex_position
      - profile
      - defect
      - admissibility
      title: CharacteristicKind
      description: 'What a characteristic measures: lambda_i of a tip, the position of A / A'', the line

        profile of a contact face, or Problem (1) on the measured jaw (docs/formats.md).'
    CharacteristicResult:
      properties:
        name:
          type: string
          title: Name
          description: '`lambda:R1.p`, `vertex:R2.q`, `profile:R1`, `admissibility`'
        kind:
          $ref: '#/components/schemas/CharacteristicKind'
        feature:
          type: string
          title: Feature
          description: the endpoint or segment label (`jaw` for admissibility)
        value:
          anyOf:
          - type: number
          - type: 'null'
          title: Value
          description: measured value, mm (1/0 for admissibility)
        lower:
          anyOf:
          - type: number
          - type: 'null'
          title: Lower
          description: lower limit, mm; null when there is none
        upper:
          anyOf:
          - type: number
          - type: 'null'
          title: Upper
          description: upper limit, mm; null when there is none
        U:
          type: number
          title: U
          description: expanded uncertainty (k = 2), mm
        decision:
          $ref: '#/components/schemas/Decision'
        reason:
          type: string
          title: Reason
          description: why the value is missing or judged inconclusive/nonconform
        method:
          type: string
          title: Method
          description: the versioned definition the value was measured by (`profile/filtered-1`, `lambda/fit-1`,
            `lambda/tip-1`, ...; docs/formats.md); absent in results stored before methods were named,
            which were measured by `<kind>/fit-1`
        details:
          $ref: '#/components/schemas/CharacteristicDetails'
          description: 'what the value was measured from: for `profile` the filter and its cut-offs, the
            end trim, the evaluated length, the fitted line''s offset and tilt; for `defect` its position
            and size (docs/formats.md)'
        budget:
          items:
            $ref: '#/components/schemas/BudgetComponent'
          type: array
          title: Budget
          description: 'the uncertainty budget: one entry per component (`component`, standard `u` mm,
            `note`), combined into U (docs/inspection.md §5)'
      type: object
      required:
      - name
      - kind
      - feature
      - value
      - lower
      - upper
      - U
      - decision
      - reason
      title: CharacteristicResult
      description: One judged characteristic (ISO 14253-1 decision with expanded uncertainty U).
    DatumPlaneFit:
      properties:
        n_points:
          type: integer
          title: N Points
          description: points in the plane fit
        rms:
          type: number
          title: Rms
          description: residual of the plane fit, mm
        source:
          type: string
          enum:
          - face
          - simulator
          title: Source
          description: '`face`: fitted on the datum face; `simulator`: the surface plate the jaw rests
            on, where the face was not captured (ISO 5459)'
      type: object
      required:
      - n_points
      - rms
      title: DatumPlaneFit
      description: A datum plane fitted on the scan (D1 or D2), or its simulator.
    DatumResult:
      properties:
        D1:
          anyOf:
          - $ref: '#/components/schemas/DatumPlaneFit'
          - type: 'null'
          description: null when D1 neither fitted nor simulated
        D2:
          anyOf:
          - $ref: '#/components/schemas/DatumPlaneFit'
          - type: 'null'
          description: null when D2 neither fitted nor simulated
        D3:
          $ref: '#/components/schemas/DatumSideWalls'
        u_x:
          type: number
          title: U X
          description: standard uncertainty of the D1 offset (moves every x), mm
        u_z:
          type: number
          title: U Z
          description: standard uncertainty of the D2 offset (moves every z), mm
        u_rot_rad:
          type: number
          title: U Rot Rad
          description: standard uncertainty of the in-profile rotation, rad
        mode:
          type: string
          enum:
          - datum
          - datum+simulator
          - fixture
          - best-fit
          title: Mode
          description: the alignment used (as the result's alignment)
        missing:
          items:
            type: string
          type: array
          title: Missing
          description: datum faces that were not captured, each with the reason
        best_fit:
          $ref: '#/components/schemas/BestFitRecord'
          description: 'only with alignment best-fit: the fit''s record'
        scene:
          $ref: '#/components/schemas/SceneRecord'
          description: how the jaw was found in the scene
      type: object
      required:
      - D1
      - D2
      - D3
      - u_x
      - u_z
      - u_rot_rad
      title: DatumResult
      description: 'The datum frame D1|D2|D3 of DESIGN.md §5.3 and its standard uncertainties (those of

        whichever alignment was used; they enter every U).'
    DatumSideWalls:
      properties:
        method:
          type: string
          title: Method
          description: how D3 was found
        depth_measured:
          type: number
          title: Depth Measured
          description: measured jaw depth along y, mm
      type: object
      required:
      - method
      - depth_measured
      title: DatumSideWalls
      description: 'The third datum D3: the extent of the side walls along the extrusion (y).'
    Decision:
      type: string
      enum:
      - conform
      - nonconform
      - inconclusive
      title: Decision
      description: ISO 14253-1 decision of one characteristic.
    DesignCreate:
      properties:
        part_id:
          type: string
          title: Part Id
        name:
          type: string
          maxLength: 200
          minLength: 1
          title: Name
        design:
          additionalProperties: true
          type: object
          title: Design
          description: Design document (docs/formats.md).
      additionalProperties: false
      type: object
      required:
      - part_id
      - name
      - design
      title: DesignCreate
    DesignPublic:
      properties:
        id:
          type: string
          title: Id
        part_id:
          type: string
          title: Part Id
        name:
          type: string
          title: Name
        digest:
          type: string
          title: Digest
          description: sha256 of the canonical design JSON.
        design:
          additionalProperties: true
          type: object
          title: Design
        admissible:
          type: boolean
          title: Admissible
          description: Problem (1) on this J_max (core.mechanics.admissibility).
        failures:
          items:
            type: string
          type: array
          title: Failures
        created_at:
          type: string
          format: date-time
          title: Created At
        links:
          $ref: '#/components/schemas/Links'
      type: object
      required:
      - id
      - part_id
      - name
      - digest
      - design
      - admissible
      - failures
      - created_at
      - links
      title: DesignPublic
    DesignSynthesisCreate:
      properties:
        part_id:
          type: string
          title: Part Id
          description: The catalogue part the design is for (404 when unknown).
        part:
          additionalProperties: true
          type: object
          title: Part
          description: 'Part document: a design document without `jaws` (docs/formats.md).'
        store:
          type: boolean
          title: Store
          description: Save the synthesized design as a design of the part.
          default: false
        name:
          anyOf:
          - type: string
            maxLength: 200
            minLength: 1
          - type: 'null'
          title: Name
          description: Name of the stored design.
      additionalProperties: false
      type: object
      required:
      - part_id
      - part
      title: DesignSynthesisCreate
    DesignSynthesisPublic:
      properties:
        id:
          type: string
          title: Id
        part_id:
          type: string
          title: Part Id
        name:
          type: string
          title: Name
        state:
          type: string
          enum:
          - queued
          - running
          - completed
          - failed
          title: State
        store:
          type: boolean
          title: Store
        found:
          anyOf:
          - type: boolean
          - type: 'null'
          title: Found
          description: An admissible design was found (once run).
        design:
          anyOf:
          - additionalProperties: true
            type: object
          - type: 'null'
          title: Design
          description: The synthesized J_max document.
        contact_length_mm:
          anyOf:
          - type: number
          - type: 'null'
          title: Contact Length Mm
        tolerance_class:
          anyOf:
          - $ref: '#/components/schemas/SynthesisClassSummary'
          - type: 'null'
          description: Summary of the design's tolerance class (Problem (2)).
        result:
          anyOf:
          - additionalProperties: true
            type: object
          - type: 'null'
          title: Result
          description: The synthesis document (format jawqc.design-synthesis/1).
        problem:
          anyOf:
          - additionalProperties: true
            type: object
          - type: 'null'
          title: Problem
          description: Why it failed (e.g. no-admissible-jaw naming the requirement).
        design_id:
          anyOf:
          - type: string
          - type: 'null'
          title: Design Id
        job_id:
          anyOf:
          - type: string
          - type: 'null'
          title: Job Id
        created_at:
          type: string
          format: date-time
          title: Created At
        completed_at:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          title: Completed At
        links:
          $ref: '#/components/schemas/Links'
      type: object
      required:
      - id
      - part_id
      - name
      - state
      - store
      - created_at
      - completed_at
      - links
      title: DesignSynthesisPublic
    DesignsPublic:
      properties:
        data:
          items:
            $ref: '#/components/schemas/DesignPublic'
          type: array
          title: Data
        count:
          type: integer
          title: Count
        next_cursor:
          anyOf:
          - type: string
          - type: 'null'
          title: Next Cursor
      type: object
      required:
      - data
      - count
      title: DesignsPublic
    DispositionActionResult:
      properties:
        characteristic:
          type: string
          title: Characteristic
          description: the characteristic's `name`
        feature:
          type: string
          title: Feature
          description: the characteristic's `feature`
        category:
          type: string
          enum:
          - rework
          - remachine_or_scrap
          - concession
          title: Category
        instruction:
          type: string
          title: Instruction
          description: one sentence for the shop floor, with the amounts
        face:
          anyOf:
          - type: string
          - type: 'null'
          title: Face
          description: what to machine (`"R1"`, `"horizontal through R1.p"`); null for a concession
        amount_mm:
          anyOf:
          - type: number
          - type: 'null'
          title: Amount Mm
          description: 'rework: the least removal after which it conforms (limit shrunk by U); re-machine/scrap:
            the material missing beyond the limit; mm'
        target_mm:
          anyOf:
          - type: number
          - type: 'null'
          title: Target Mm
          description: 'rework: the removal to the manufacturing target, mm'
        evidence:
          additionalProperties: true
          type: object
          title: Evidence
          description: the numbers the action was derived from (keys depend on the kind of characteristic,
            docs/formats.md)
      type: object
      required:
      - characteristic
      - feature
      - category
      - instruction
      - face
      - amount_mm
      - target_mm
      - evidence
      title: DispositionActionResult
      description: What to do with one nonconforming characteristic (core.scan.disposition).
    DispositionResult:
      properties:
        overall:
          type: string
          enum:
          - rework
          - remachine_or_scrap
          - concession
          title: Overall
          description: the worst action (remachine_or_scrap > rework > concession)
        summary:
          type: string
          title: Summary
          description: the overall disposition in words, with counts
        actions:
          items:
            $ref: '#/components/schemas/DispositionActionResult'
          type: array
          title: Actions
          description: one per nonconforming characteristic, in the order of `characteristics`
        remeasure:
          items:
            type: string
          type: array
          title: Remeasure
          description: names of the inconclusive characteristics
      type: object
      required:
      - overall
      - summary
      - actions
      - remeasure
      title: DispositionResult
      description: 'The disposition of a failed inspection: the worst action, in words, and each action.'
    EventType:
      type: string
      enum:
      - inspection.completed
      - inspection.rejected
      - batch.completed
      title: EventType
      description: The events an endpoint can subscribe to (the registry; the API's enum derives from
        it).
    Fixture:
      properties:
        scan_from_jaw:
          items:
            items:
              type: number
            type: array
          type: array
          maxItems: 4
          minItems: 4
          title: Scan From Jaw
          description: '4x4 row-major rigid transform, mm: jaw frame W -> scanner coordinates'
        u_translation_mm:
          type: number
          maximum: 10.0
          minimum: 0.0
          title: U Translation Mm
          description: standard uncertainty, mm
        u_rotation_deg:
          type: number
          maximum: 10.0
          minimum: 0.0
          title: U Rotation Deg
          description: standard uncertainty, degrees
      additionalProperties: false
      type: object
      required:
      - scan_from_jaw
      - u_translation_mm
      - u_rotation_deg
      title: Fixture
      description: The calibrated fixture frame of a station (also the ``jawqc inspect --fixture`` file).
    Health:
      properties:
        status:
          type: string
          title: Status
      type: object
      required:
      - status
      title: Health
    InspectionPublic:
      properties:
        id:
          type: string
          title: Id
        state:
          type: string
          enum:
          - queued
          - running
          - completed
          - rejected
          title: State
        verdict:
          anyOf:
          - $ref: '#/components/schemas/InspectionVerdict'
          - type: 'null'
        class_revision:
          type: string
          title: Class Revision
        side:
          type: string
          enum:
          - right
          - left
          title: Side
        serial:
          anyOf:
          - type: string
          - type: 'null'
          title: Serial
        station:
          anyOf:
          - type: string
          - type: 'null'
          title: Station
        operator:
          anyOf:
          - type: string
          - type: 'null'
          title: Operator
        lot:
          anyOf:
          - type: string
          - type: 'null'
          title: Lot
        filename:
          anyOf:
          - type: string
          - type: 'null'
          title: Filename
        scan_index:
          anyOf:
          - type: integer
          - type: 'null'
          title: Scan Index
          description: 'The one scan of a multi-scan file inspected; null: all, merged.'
        alignment:
          type: string
          enum:
          - datum
          - best-fit
          - fixture
          title: Alignment
          description: 'The alignment requested (datum: the default with its fallbacks).'
          default: datum
        scan:
          $ref: '#/components/schemas/ScanInfo'
        synchronous:
          type: boolean
          title: Synchronous
        job_id:
          anyOf:
          - type: string
          - type: 'null'
          title: Job Id
        result:
          anyOf:
          - $ref: '#/components/schemas/InspectionResult'
          - type: 'null'
          description: The verdict and its evidence once completed.
        problem:
          anyOf:
          - additionalProperties: true
            type: object
          - type: 'null'
          title: Problem
          description: RFC 9457 document when rejected.
        fit_seconds:
          anyOf:
          - type: number
          - type: 'null'
          title: Fit Seconds
        created_at:
          type: string
          format: date-time
          title: Created At
        completed_at:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          title: Completed At
        links:
          $ref: '#/components/schemas/Links'
      type: object
      required:
      - id
      - state
      - verdict
      - class_revision
      - side
      - serial
      - station
      - operator
      - lot
      - filename
      - scan
      - synchronous
      - job_id
      - result
      - problem
      - fit_seconds
      - created_at
      - completed_at
      - links
      title: InspectionPublic
    InspectionResult:
      properties:
        verdict:
          $ref: '#/components/schemas/InspectionVerdict'
        side:
          type: string
          enum:
          - right
          - left
          title: Side
          description: the jaw scanned
        segments:
          items:
            $ref: '#/components/schemas/SegmentResult'
          type: array
          title: Segments
          description: per contact segment, nominal order
        characteristics:
          items:
            $ref: '#/components/schemas/CharacteristicResult'
          type: array
          title: Characteristics
        admissible:
          anyOf:
          - type: boolean
          - type: 'null'
          title: Admissible
          description: Problem (1) on the measured jaw; null when it could not be built
        admissibility:
          anyOf:
          - additionalProperties: true
            type: object
          - type: 'null'
          title: Admissibility
          description: 'the full Problem (1) tree of that run (core.mechanics.admissibility AdmissibilityResult.to_dict():
            admissible, failures, per-condition details); null with admissible'
        alignment:
          type: string
          enum:
          - datum
          - datum+simulator
          - fixture
          - best-fit
          title: Alignment
          description: 'which alignment was used: `datum` (D1 and D2 fitted on the scan), `datum+simulator`
            (a datum face not captured replaced by the surface plate it rests on, ISO 5459), `fixture`
            (the station''s calibrated fixture frame), `best-fit` (the non-functional faces, contact faces
            excluded); docs/inspection.md'
        points_used:
          type: integer
          title: Points Used
          description: full-density side-wall points in the fits' selection
        n_points:
          type: integer
          title: N Points
          description: points in the scan
        class_revision:
          type: string
          title: Class Revision
          description: the class revision judged against
        datum:
          $ref: '#/components/schemas/DatumResult'
          description: the datum frame and its uncertainties
        notes:
          items:
            type: string
          type: array
          title: Notes
          description: modelling notes (e.g. what functional admissibility does not model)
        disposition:
          $ref: '#/components/schemas/DispositionResult'
          description: 'only on a FAIL: what to do with each nonconforming characteristic'
        scanner:
          $ref: '#/components/schemas/ScannerResult'
          description: 'only when the upload named a registered station: its scanner, which replaced the
            class''s scanner sigma'
      type: object
      required:
      - verdict
      - side
      - segments
      - characteristics
      - admissible
      - admissibility
      - alignment
      - points_used
      - n_points
      title: InspectionResult
      description: 'The outcome of one inspection (``core.scan.pipeline.InspectionResult.to_dict()``,
        the

        JSON of ``jawqc inspect --format json``; W frame of DESIGN.md §2, mm; docs/formats.md).'
    InspectionVerdict:
      type: string
      enum:
      - pass
      - fail
      - inconclusive
      title: InspectionVerdict
      description: Overall verdict of an inspection.
    InspectionsPublic:
      properties:
        data:
          items:
            $ref: '#/components/schemas/InspectionPublic'
          type: array
          title: Data
        count:
          type: integer
          title: Count
        next_cursor:
          anyOf:
          - type: string
          - type: 'null'
          title: Next Cursor
      type: object
      required:
      - data
      - count
      title: InspectionsPublic
    JobPublic:
      properties:
        id:
          type: string
          title: Id
        kind:
          type: string
          title: Kind
        state:
          type: string
          enum:
          - queued
          - running
          - succeeded
          - failed
          title: State
        progress:
          type: number
          maximum: 1.0
          minimum: 0.0
          title: Progress
        stage:
          type: string
          title: Stage
        attempts:
          type: integer
          title: Attempts
        inspection_id:
          anyOf:
          - type: string
          - type: 'null'
          title: Inspection Id
        created_at:
          type: string
          format: date-time
          title: Created At
        started_at:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          title: Started At
        finished_at:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          title: Finished At
        links:
          $ref: '#/components/schemas/Links'
      type: object
      required:
      - id
      - kind
      - state
      - progress
      - stage
      - attempts
      - inspection_id
      - created_at
      - started_at
      - finished_at
      - links
      title: JobPublic
    Links:
      properties:
        self:
          type: string
          title: Self
      additionalProperties: true
      type: object
      required:
      - self
      title: Links
      description: Hyperlinks to related resources (absolute paths).
    PartCreate:
      properties:
        name:
          type: string
          maxLength: 200
          minLength: 1
          title: Name
          description: Part number / name (unique).
        description:
          type: string
          maxLength: 10000
          title: Description
          default: ''
      additionalProperties: false
      type: object
      required:
      - name
      title: PartCreate
    PartPublic:
      properties:
        id:
          type: string
          title: Id
        name:
          type: string
          title: Name
        description:
          type: string
          title: Description
        created_at:
          type: string
          format: date-time
          title: Created At
        links:
          $ref: '#/components/schemas/Links'
      type: object
      required:
      - id
      - name
      - description
      - created_at
      - links
      title: PartPublic
    PartsPublic:
      properties:
        data:
          items:
            $ref: '#/components/schemas/PartPublic'
          type: array
          title: Data
        count:
          type: integer
          title: Count
          description: Items matching the filters (all pages).
        next_cursor:
          anyOf:
          - type: string
          - type: 'null'
          title: Next Cursor
      type: object
      required:
      - data
      - count
      title: PartsPublic
    Readiness:
      properties:
        status:
          type: string
          enum:
          - ok
          - unavailable
          title: Status
        database:
          type: string
          title: Database
          description: A real write (rolled back) and the database file check
        data_dir:
          type: string
          title: Data Dir
          description: Free space, and a block written, fsynced and removed
        job_pool:
          type: string
          title: Job Pool
          description: '`ok`, `disabled` (no job threads here) or why not'
        free_bytes:
          anyOf:
          - type: integer
          - type: 'null'
          title: Free Bytes
          description: Bytes free in the data directory
      type: object
      required:
      - status
      - database
      - data_dir
      - job_pool
      - free_bytes
      title: Readiness
      description: 'Each check is ``ok`` or ``<problem kind>: <why>`` (the kinds of docs/api.md).'
    ScanInfo:
      properties:
        sha256:
          type: string
          title: Sha256
        size:
          type: integer
          title: Size
        format:
          type: string
          title: Format
        n_points:
          type: integer
          title: N Points
      type: object
      required:
      - sha256
      - size
      - format
      - n_points
      title: ScanInfo
    ScannerResult:
      properties:
        station:
          type: string
          title: Station
          description: the station's name
        sigma:
          anyOf:
          - type: number
          - type: 'null'
          title: Sigma
          description: 'the station''s scanner sigma, mm; null: the class''s'
        registration_error:
          anyOf:
          - type: number
          - type: 'null'
          title: Registration Error
          description: the station's multi-view registration error, mm (1 sigma)
        sigma_used:
          type: number
          title: Sigma Used
          description: the per-point sigma the fits used (the station's, or the class's), mm; the registration
            error is a budget component of its own (issue 12)
      type: object
      required:
      - station
      - sigma
      - registration_error
      - sigma_used
      title: ScannerResult
      description: The registered station's scanner an inspection ran with (DESIGN.md §6, issue 12).
    SceneRecord:
      properties:
        planes_removed:
          type: integer
          title: Planes Removed
          description: planes larger than the jaw removed (table, vise)
        plane_extents_mm:
          items:
            type: number
          type: array
          title: Plane Extents Mm
          description: their extents, mm
        components:
          type: integer
          title: Components
          description: connected components of the rest
        component_voxels:
          type: integer
          title: Component Voxels
          description: scene voxels of the component kept as the jaw
        isolated:
          type: boolean
          title: Isolated
          description: 'false: the scan was the jaw alone (nothing removed)'
      type: object
      required:
      - planes_removed
      - plane_extents_mm
      - components
      - component_voxels
      - isolated
      title: SceneRecord
      description: 'How the jaw was found in the scan (issue 12): scene planes removed, components.'
    SegmentResult:
      properties:
        label:
          type: string
          title: Label
          description: '`R1`… on jaw R, `L1`… on jaw L'
        p:
          anyOf:
          - items:
              type: number
            type: array
            maxItems: 2
            minItems: 2
          - type: 'null'
          title: P
          description: measured endpoint p [x, z]; null if unmeasurable
        q:
          anyOf:
          - items:
              type: number
            type: array
            maxItems: 2
            minItems: 2
          - type: 'null'
          title: Q
          description: measured endpoint q [x, z]; null if unmeasurable
        lambda_p:
          anyOf:
          - type: number
          - type: 'null'
          title: Lambda P
          description: λ_i of p when it is a tip, mm; null for A / A' or unmeasurable
        lambda_q:
          anyOf:
          - type: number
          - type: 'null'
          title: Lambda Q
          description: λ_i of q when it is a tip, mm; null for A / A' or unmeasurable
        profile_dev:
          anyOf:
          - type: number
          - type: 'null'
          title: Profile Dev
          description: the profile characteristic's value, mm; null if the face is unmeasured
        U:
          anyOf:
          - type: number
          - type: 'null'
          title: U
          description: expanded uncertainty (k = 2) of profile_dev, mm
        rms:
          anyOf:
          - type: number
          - type: 'null'
          title: Rms
          description: residual of the face fit, mm
        n_points:
          type: integer
          title: N Points
          description: points in the face fit
        reason:
          type: string
          title: Reason
          description: why something is unmeasured; empty when all is measured
      type: object
      required:
      - label
      - p
      - q
      - lambda_p
      - lambda_q
      - profile_dev
      - U
      - rms
      - n_points
      - reason
      title: SegmentResult
      description: One contact segment of the measured jaw, in nominal order (W frame, mm).
    StationCreate:
      properties:
        name:
          type: string
          maxLength: 200
          minLength: 1
          title: Name
          description: what an upload's station names
        description:
          type: string
          maxLength: 2000
          title: Description
          default: ''
        sigma:
          anyOf:
          - type: number
            maximum: 10.0
            exclusiveMinimum: 0.0
          - type: 'null'
          title: Sigma
          description: 'mm (1 sigma); null: the tolerance class''s scanner sigma'
        registration_error:
          anyOf:
          - type: number
            maximum: 10.0
            minimum: 0.0
          - type: 'null'
          title: Registration Error
          description: multi-view registration error, mm (1 sigma)
        fixture:
          anyOf:
          - $ref: '#/components/schemas/Fixture'
          - type: 'null'
      additionalProperties: false
      type: object
      required:
      - name
      title: StationCreate
    StationPublic:
      properties:
        id:
          type: string
          title: Id
        name:
          type: string
          title: Name
        description:
          type: string
          title: Description
        sigma:
          anyOf:
          - type: number
          - type: 'null'
          title: Sigma
        registration_error:
          anyOf:
          - type: number
          - type: 'null'
          title: Registration Error
        fixture:
          anyOf:
          - $ref: '#/components/schemas/Fixture'
          - type: 'null'
        created_at:
          type: string
          format: date-time
          title: Created At
        updated_at:
          type: string
          format: date-time
          title: Updated At
        links:
          $ref: '#/components/schemas/Links'
      type: object
      required:
      - id
      - name
      - description
      - sigma
      - registration_error
      - fixture
      - created_at
      - updated_at
      - links
      title: StationPublic
    StationUpdate:
      properties:
        name:
          anyOf:
          - type: string
            maxLength: 200
            minLength: 1
          - type: 'null'
          title: Name
        description:
          anyOf:
          - type: string
            maxLength: 2000
          - type: 'null'
          title: Description
        sigma:
          anyOf:
          - type: number
            maximum: 10.0
            exclusiveMinimum: 0.0
          - type: 'null'
          title: Sigma
          description: 'mm (1 sigma); null: the tolerance class''s scanner sigma'
        registration_error:
          anyOf:
          - type: number
            maximum: 10.0
            minimum: 0.0
          - type: 'null'
          title: Registration Error
        fixture:
          anyOf:
          - $ref: '#/components/schemas/Fixture'
          - type: 'null'
      additionalProperties: false
      type: object
      title: StationUpdate
      description: Only the fields present change; ``null`` clears sigma, registration_error, fixture.
    StationsPublic:
      properties:
        data:
          items:
            $ref: '#/components/schemas/StationPublic'
          type: array
          title: Data
        count:
          type: integer
          title: Count
        next_cursor:
          anyOf:
          - type: string
          - type: 'null'
          title: Next Cursor
      type: object
      required:
      - data
      - count
      title: StationsPublic
    SupersessionPublic:
      properties:
        revision:
          type: string
          title: Revision
        superseded_by:
          type: string
          title: Superseded By
        superseded_at:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          title: Superseded At
        lambda_max:
          anyOf:
          - type: number
          - type: 'null'
          title: Lambda Max
          description: This (superseded) revision's lambda_max, mm.
        binding:
          anyOf:
          - type: string
          - type: 'null'
          title: Binding
        new_lambda_max:
          anyOf:
          - type: number
          - type: 'null'
          title: New Lambda Max
          description: The replacing revision's lambda_max, mm.
        new_binding:
          anyOf:
          - type: string
          - type: 'null'
          title: New Binding
        inspections_count:
          type: integer
          title: Inspections Count
          description: Inspections judged against this revision.
        inspections:
          items:
            $ref: '#/components/schemas/AffectedInspection'
          type: array
          title: Inspections
          description: Those inspections, oldest first (the first ``limit``).
        links:
          $ref: '#/components/schemas/Links'
      type: object
      required:
      - revision
      - superseded_by
      - superseded_at
      - lambda_max
      - binding
      - new_lambda_max
      - new_binding
      - inspections_count
      - inspections
      - links
      title: SupersessionPublic
      description: A superseded revision, its replacement and the inspections judged against it.
    SynthesisClassSummary:
      properties:
        revision:
          type: string
          title: Revision
        lambda_max:
          anyOf:
          - type: number
          - type: 'null'
          title: Lambda Max
        binding:
          anyOf:
          - type: string
          - type: 'null'
          title: Binding
      type: object
      required:
      - revision
      - lambda_max
      - binding
      title: SynthesisClassSummary
    ToleranceClassCreate:
      properties:
        design_id:
          type: string
          title: Design Id
        t_vertex:
          type: number
          maximum: 10.0
          exclusiveMinimum: 0.0
          title: T Vertex
          description: Vertex position tolerance, mm.
          default: 0.1
        t_profile:
          type: number
          maximum: 10.0
          exclusiveMinimum: 0.0
          title: T Profile
          description: Profile tolerance, mm.
          default: 0.1
        scanner_sigma:
          anyOf:
          - type: number
            maximum: 10.0
            exclusiveMinimum: 0.0
          - type: 'null'
          title: Scanner Sigma
          description: Stated scanner accuracy (1 sigma), mm; default from core.
      additionalProperties: false
      type: object
      required:
      - design_id
      title: ToleranceClassCreate
    ToleranceClassPublic:
      properties:
        revision:
          type: string
          title: Revision
          description: sha256 of the class content; the class's identity.
        design_id:
          type: string
          title: Design Id
        t_vertex:
          type: number
          title: T Vertex
        t_profile:
          type: number
          title: T Profile
        scanner_sigma:
          type: number
          title: Scanner Sigma
        lambda_max:
          anyOf:
          - type: number
          - type: 'null'
          title: Lambda Max
        binding:
          anyOf:
          - type: string
          - type: 'null'
          title: Binding
          description: 'What bounds lambda_max: "LENGTH(<segment>)", "FORM_CLOSURE" or "RECHECK" (the
            class''s re-check lowered it, docs/errata.md 10.2); null for an empty class.'
        binding_kind:
          anyOf:
          - type: string
            enum:
            - LENGTH
            - FORM_CLOSURE
            - RECHECK
          - type: 'null'
          title: Binding Kind
          description: '``binding`` without the segment.'
        created_at:
          type: string
          format: date-time
          title: Created At
        superseded_by:
          anyOf:
          - type: string
          - type: 'null'
          title: Superseded By
          description: 'The revision that replaces this one: a later mechanics version computed another
            class for the same design and parameters (this revision is kept unchanged; GET .../supersession
            lists the inspections judged against it).'
        superseded_at:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          title: Superseded At
        verified_mechanics:
          anyOf:
          - type: string
          - type: 'null'
          title: Verified Mechanics
          description: Mechanics version that last re-checked (or computed) this revision.
        document:
          additionalProperties: true
          type: object
          title: Document
          description: The class file (jawqc.tolerance-class/1).
        links:
          $ref: '#/components/schemas/Links'
      type: object
      required:
      - revision
      - design_id
      - t_vertex
      - t_profile
      - scanner_sigma
      - lambda_max
      - binding
      - binding_kind
      - created_at
      - document
      - links
      title: ToleranceClassPublic
    ToleranceClassesPublic:
      properties:
        data:
          items:
            $ref: '#/components/schemas/ToleranceClassPublic'
          type: array
          title: Data
        count:
          type: integer
          title: Count
        next_cursor:
          anyOf:
          - type: string
          - type: 'null'
          title: Next Cursor
      type: object
      required:
      - data
      - count
      title: ToleranceClassesPublic
    WebhookAttemptPublic:
      properties:
        number:
          type: integer
          title: Number
          description: 1 for the first attempt.
        started_at:
          type: string
          format: date-time
          title: Started At
        latency_ms:
          type: number
          title: Latency Ms
          description: From resolving the host to the end of the answer.
        address:
          anyOf:
          - type: string
          - type: 'null'
          title: Address
          description: The checked address connected to (ip:port).
        status_code:
          anyOf:
          - type: integer
          - type: 'null'
          title: Status Code
          description: The receiver's HTTP status, if it answered.
        error:
          anyOf:
          - type: string
          - type: 'null'
          title: Error
          description: Why the attempt did not deliver.
        response_excerpt:
          anyOf:
          - type: string
          - type: 'null'
          title: Response Excerpt
          description: The start of the receiver's answer.
      type: object
      required:
      - number
      - started_at
      - latency_ms
      - address
      - status_code
      - error
      - response_excerpt
      title: WebhookAttemptPublic
    WebhookCreate:
      properties:
        url:
          type: string
          maxLength: 2000
          minLength: 1
          title: Url
          description: http(s) URL the events are POSTed to. Loopback, link-local and private addresses
            are refused unless JAWQC_WEBHOOK_ALLOW lists them (422 webhook-url-refused).
        events:
          items:
            $ref: '#/components/schemas/EventType'
          type: array
          minItems: 1
          title: Events
          description: Event types to receive.
        description:
          type: string
          maxLength: 2000
          title: Description
          default: ''
      additionalProperties: false
      type: object
      required:
      - url
      - events
      title: WebhookCreate
    WebhookCreated:
      properties:
        id:
          type: string
          title: Id
        url:
          type: string
          title: Url
        events:
          items:
            $ref: '#/components/schemas/EventType'
          type: array
          title: Events
        description:
          type: string
          title: Description
        enabled:
          type: boolean
          title: Enabled
        disabled_reason:
          anyOf:
          - type: string
          - type: 'null'
          title: Disabled Reason
          description: Why it was disabled (e.g. a 410 answer).
        disabled_at:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          title: Disabled At
        created_at:
          type: string
          format: date-time
          title: Created At
        updated_at:
          type: string
          format: date-time
          title: Updated At
        links:
          $ref: '#/components/schemas/Links'
        secret:
          type: string
          title: Secret
          description: The signing secret `whsec_<base64>` (Standard Webhooks); shown once.
      type: object
      required:
      - id
      - url
      - events
      - description
      - enabled
      - disabled_reason
      - disabled_at
      - created_at
      - updated_at
      - links
      - secret
      title: WebhookCreated
    WebhookDeliveriesPublic:
      properties:
        data:
          items:
            $ref: '#/components/schemas/WebhookDeliveryPublic'
          type: array
          title: Data
        count:
          type: integer
          title: Count
        next_cursor:
          anyOf:
          - type: string
          - type: 'null'
          title: Next Cursor
      type: object
      required:
      - data
      - count
      title: WebhookDeliveriesPublic
    WebhookDeliveryPublic:
      properties:
        id:
          type: string
          title: Id
          description: 'The `webhook-id` header of every attempt (stable: de-duplicate).'
        webhook_id:
          type: string
          title: Webhook Id
        event_type:
          $ref: '#/components/schemas/EventType'
        state:
          type: string
          enum:
          - pending
          - delivered
          - failed
          title: State
        attempt_count:
          type: integer
          title: Attempt Count
        next_attempt_at:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          title: Next Attempt At
          description: The next retry while pending.
        last_status_code:
          anyOf:
          - type: integer
          - type: 'null'
          title: Last Status Code
        last_error:
          anyOf:
          - type: string
          - type: 'null'
          title: Last Error
        created_at:
          type: string
          format: date-time
          title: Created At
        delivered_at:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          title: Delivered At
        payload:
          additionalProperties: true
          type: object
          title: Payload
          description: 'The body sent: {type, timestamp, data}.'
        attempts:
          items:
            $ref: '#/components/schemas/WebhookAttemptPublic'
          type: array
          title: Attempts
        links:
          $ref: '#/components/schemas/Links'
      type: object
      required:
      - id
      - webhook_id
      - event_type
      - state
      - attempt_count
      - next_attempt_at
      - last_status_code
      - last_error
      - created_at
      - delivered_at
      - payload
      - attempts
      - links
      title: WebhookDeliveryPublic
    WebhookPublic:
      properties:
        id:
          type: string
          title: Id
        url:
          type: string
          title: Url
        events:
          items:
            $ref: '#/components/schemas/EventType'
          type: array
          title: Events
        description:
          type: string
          title: Description
        enabled:
          type: boolean
          title: Enabled
        disabled_reason:
          anyOf:
          - type: string
          - type: 'null'
          title: Disabled Reason
          description: Why it was disabled (e.g. a 410 answer).
        disabled_at:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          title: Disabled At
        created_at:
          type: string
          format: date-time
          title: Created At
        updated_at:
          type: string
          format: date-time
          title: Updated At
        links:
          $ref: '#/components/schemas/Links'
      type: object
      required:
      - id
      - url
      - events
      - description
      - enabled
      - disabled_reason
      - disabled_at
      - created_at
      - updated_at
      - links
      title: WebhookPublic
    WebhookUpdate:
      properties:
        url:
          anyOf:
          - type: string
            maxLength: 2000
            minLength: 1
          - type: 'null'
          title: Url
        events:
          anyOf:
          - items:
              $ref: '#/components/schemas/EventType'
            type: array
            minItems: 1
          - type: 'null'
          title: Events
        description:
          anyOf:
          - type: string
            maxLength: 2000
          - type: 'null'
          title: Description
        enabled:
          anyOf:
          - type: boolean
          - type: 'null'
          title: Enabled
      additionalProperties: false
      type: object
      title: WebhookUpdate
      description: 'Fields to change (absent = unchanged). ``enabled: true`` re-enables a disabled endpoint.'
    WebhooksPublic:
      properties:
        data:
          items:
            $ref: '#/components/schemas/WebhookPublic'
          type: array
          title: Data
        count:
          type: integer
          title: Count
        next_cursor:
          anyOf:
          - type: string
          - type: 'null'
          title: Next Cursor
      type: object
      required:
      - data
      - count
      title: WebhooksPublic
    Problem:
      additionalProperties: true
      description: RFC 9457 problem document (extension members allowed).
      properties:
        type:
          title: Type
          type: string
        title:
          title: Title
          type: string
        status:
          title: Status
          type: integer
        detail:
          anyOf:
          - type: string
          - type: 'null'
          default: null
          title: Detail
        instance:
          anyOf:
          - type: string
          - type: 'null'
          default: null
          title: Instance
      required:
      - type
      - title
      - status
      title: Problem
      type: object
  securitySchemes:
    APIKeyHeader:
      type: apiKey
      description: jawqc API key
      in: header
      name: X-API-Key
    HTTPBearer:
      type: http
      description: jawqc API key as a bearer token
      scheme: bearer
tags:
- name: parts
  description: Parts (part numbers).
- name: designs
  description: Nominal jaw designs J_max of a part.
- name: tolerance-classes
  description: Immutable tolerance classes [J_min, J_max].
- name: admissibility
  description: Stateless Problem (1) checks.
- name: inspections
  description: Scan uploads and their verdicts.
- name: batches
  description: Many scans in one upload, and their report.
- name: spc
  description: Yield and process capability per class or design.
- name: jobs
  description: Asynchronous work and its progress.
- name: webhooks
  description: Signed MES push (Standard Webhooks; admin).
- name: api-keys
  description: API keys (admin).
- name: operations
  description: Health, readiness, metrics.
