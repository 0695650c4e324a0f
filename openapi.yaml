openapi: 3.1.0
info:
  title: PhysMem
  description: 'PhysMem turns what robots report into verified physical principles and serves them to
    a frozen planner before each decision. Every path but `/healthz` and `/readyz` takes `Authorization:
    Bearer <key>`.'
  version: 0.1.0
paths:
  /v1/spaces/{space}/context:
    get:
      tags:
      - memory
      summary: Get Context
      description: The rules that apply to this action and state, ranked, and the prompt block.
      operationId: getContext
      security:
      - HTTPBearer: []
      parameters:
      - name: space
        in: path
        required: true
        schema:
          type: string
          title: Space
      - name: k
        in: query
        required: false
        schema:
          anyOf:
          - type: integer
            maximum: 50
            minimum: 0
          - type: 'null'
          description: Principles to serve
          title: K
        description: Principles to serve
      - name: action_type
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            maxLength: 100
          - type: 'null'
          title: Action Type
      - name: q
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            maxLength: 1000
          - type: 'null'
          description: Text to rank by
          title: Q
        description: Text to rank by
      - name: state
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            maxLength: 4000
          - type: 'null'
          description: The symbolic state as JSON
          title: State
        description: The symbolic state as JSON
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ContextRead'
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: No such space or record
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
  /v1/spaces/{space}/consolidate:
    post:
      tags:
      - memory
      summary: Consolidate Space
      description: 'Run one consolidation cycle now and answer its report. The cycle manages its own

        transactions, so this route holds none while it runs.'
      operationId: consolidateSpace
      security:
      - HTTPBearer: []
      parameters:
      - name: space
        in: path
        required: true
        schema:
          type: string
          title: Space
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ConsolidationReportRead'
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: No such space or record
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '409':
          description: Conflicts with what is stored
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
  /v1/spaces/{space}/stats:
    get:
      tags:
      - memory
      summary: Get Stats
      description: Counts per tier, resonance per episode, and the latest consolidation reports.
      operationId: getStats
      security:
      - HTTPBearer: []
      parameters:
      - name: space
        in: path
        required: true
        schema:
          type: string
          title: Space
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/StatsRead'
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: No such space or record
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
  /v1/spaces/{space}/experiences:
    post:
      tags:
      - experiences
      summary: Record Experiences
      description: 'Store one experience, or a batch as `{"experiences": [...]}`; answers rho and surprise.'
      operationId: recordExperiences
      security:
      - HTTPBearer: []
      parameters:
      - name: space
        in: path
        required: true
        schema:
          type: string
          title: Space
      requestBody:
        required: true
        content:
          application/json:
            schema:
              oneOf:
              - $ref: '#/components/schemas/ExperienceCreate'
              - $ref: '#/components/schemas/ExperienceBatch'
              title: Body
      responses:
        '201':
          description: Successful Response
          content:
            application/json:
              schema:
                anyOf:
                - $ref: '#/components/schemas/RecordResult'
                - $ref: '#/components/schemas/RecordBatchResult'
                title: Response Recordexperiences
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: No such space or record
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '409':
          description: Conflicts with what is stored
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '413':
          description: Body larger than the configured limit
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '200':
          description: 'Every experience was a retry: the first answers again'
          content:
            application/json:
              schema:
                anyOf:
                - $ref: '#/components/schemas/RecordResult'
                - $ref: '#/components/schemas/RecordBatchResult'
                title: Response 200 Recordexperiences
    get:
      tags:
      - experiences
      summary: List Experiences
      operationId: listExperiences
      security:
      - HTTPBearer: []
      parameters:
      - name: space
        in: path
        required: true
        schema:
          type: string
          title: Space
      - name: episode
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            maxLength: 100
          - type: 'null'
          title: Episode
      - name: action_type
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            maxLength: 100
          - type: 'null'
          title: Action Type
      - name: success
        in: query
        required: false
        schema:
          anyOf:
          - type: boolean
          - type: 'null'
          title: Success
      - name: folded
        in: query
        required: false
        schema:
          anyOf:
          - type: boolean
          - type: 'null'
          title: Folded
      - name: cursor
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            maxLength: 512
          - type: 'null'
          description: next_cursor of the previous page
          title: Cursor
        description: next_cursor of the previous page
      - name: limit
        in: query
        required: false
        schema:
          type: integer
          maximum: 500
          minimum: 1
          default: 100
          title: Limit
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Page_ExperienceRead_'
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: No such space or record
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
  /v1/spaces/{space}/episodes/{episode}/end:
    post:
      tags:
      - experiences
      summary: End Episode
      description: 'Tick the space''s episode clock: decay, collection, and whether consolidation is due.

        Ending an episode again answers what the first end did.'
      operationId: endEpisode
      security:
      - HTTPBearer: []
      parameters:
      - name: space
        in: path
        required: true
        schema:
          type: string
          title: Space
      - name: episode
        in: path
        required: true
        schema:
          type: string
          maxLength: 100
          pattern: ^[A-Za-z0-9._:-]+$
          title: Episode
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/EpisodeEnd'
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/EpisodeEndResult'
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: No such space or record
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '409':
          description: Conflicts with what is stored
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
  /v1/spaces/{space}/keyframes/{name}:
    get:
      tags:
      - experiences
      summary: Get Keyframe
      description: A keyframe an experience carried inline; its `observation.keyframes[].uri` links here.
      operationId: getKeyframe
      security:
      - HTTPBearer: []
      parameters:
      - name: space
        in: path
        required: true
        schema:
          type: string
          title: Space
      - name: name
        in: path
        required: true
        schema:
          type: string
          maxLength: 80
          pattern: ^[0-9a-f]{64}\.(png|jpg|webp)$
          title: Name
      responses:
        '200':
          description: The image, as stored
          content:
            image/png: {}
            image/jpeg: {}
            image/webp: {}
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: No such space or record
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
  /healthz:
    get:
      tags:
      - operations
      summary: Healthz
      description: 'The process is up. Answered on the event loop: a busy thread pool is not a dead

        process, and a liveness probe should not say it is.'
      operationId: healthz
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                additionalProperties:
                  type: string
                type: object
                title: Response Healthz
  /readyz:
    get:
      tags:
      - operations
      summary: Readyz
      description: The database answers and its schema is at the migration head.
      operationId: readyz
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                title: Response Readyz
        '503':
          description: Database unreachable or not at the migration head
  /metrics:
    get:
      tags:
      - operations
      summary: Metrics
      description: 'Prometheus text format: requests, latency, experiences, rules per tier. A key scoped

        to some spaces sees only the series of those spaces.'
      operationId: metrics
      responses:
        '200':
          description: Prometheus text exposition
          content:
            text/plain: {}
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
      security:
      - HTTPBearer: []
  /v1/spaces:
    post:
      tags:
      - spaces
      summary: Create Space
      operationId: createSpace
      security:
      - HTTPBearer: []
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/SpaceCreate'
      responses:
        '201':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/SpaceRead'
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '409':
          description: Conflicts with what is stored
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
    get:
      tags:
      - spaces
      summary: List Spaces
      operationId: listSpaces
      security:
      - HTTPBearer: []
      parameters:
      - name: cursor
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            maxLength: 512
          - type: 'null'
          description: next_cursor of the previous page
          title: Cursor
        description: next_cursor of the previous page
      - name: limit
        in: query
        required: false
        schema:
          type: integer
          maximum: 500
          minimum: 1
          default: 100
          title: Limit
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Page_SpaceRead_'
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
  /v1/spaces/{space}:
    get:
      tags:
      - spaces
      summary: Get Space
      operationId: getSpace
      security:
      - HTTPBearer: []
      parameters:
      - name: space
        in: path
        required: true
        schema:
          type: string
          title: Space
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/SpaceRead'
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: No such space or record
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
    patch:
      tags:
      - spaces
      summary: Update Space
      operationId: updateSpace
      security:
      - HTTPBearer: []
      parameters:
      - name: space
        in: path
        required: true
        schema:
          type: string
          title: Space
      - name: if-match
        in: header
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          description: An ETag from a GET; 412 when stale
          title: If-Match
        description: An ETag from a GET; 412 when stale
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/SpaceUpdate'
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/SpaceRead'
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: No such space or record
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '412':
          description: If-Match names an old version
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
    delete:
      tags:
      - spaces
      summary: Delete Space
      operationId: deleteSpace
      security:
      - HTTPBearer: []
      parameters:
      - name: space
        in: path
        required: true
        schema:
          type: string
          title: Space
      responses:
        '204':
          description: Successful Response
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: No such space or record
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
  /v1/spaces/{space}/hypotheses:
    get:
      tags:
      - hypotheses
      summary: List Rules
      description: 'Rules in the order `sort` names, across pages: oldest first, or by confidence, support,

        contradictions or last change, largest first. A cursor resumes the order it came from.'
      operationId: listHypotheses
      security:
      - HTTPBearer: []
      parameters:
      - name: space
        in: path
        required: true
        schema:
          type: string
          title: Space
      - name: status
        in: query
        required: false
        schema:
          anyOf:
          - enum:
            - testing
            - promoted
            - refuted
            type: string
          - type: 'null'
          title: Status
      - name: action_type
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            maxLength: 100
          - type: 'null'
          title: Action Type
      - name: cursor
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            maxLength: 512
          - type: 'null'
          description: next_cursor of the previous page
          title: Cursor
        description: next_cursor of the previous page
      - name: limit
        in: query
        required: false
        schema:
          type: integer
          maximum: 500
          minimum: 1
          default: 100
          title: Limit
      - name: sort
        in: query
        required: false
        schema:
          enum:
          - created
          - confidence
          - support
          - contradict
          - updated
          type: string
          default: created
          title: Sort
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Page_RuleRead_'
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: No such space or record
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
    post:
      tags:
      - hypotheses
      summary: Create Rule
      operationId: createHypothesis
      security:
      - HTTPBearer: []
      parameters:
      - name: space
        in: path
        required: true
        schema:
          type: string
          title: Space
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/RuleCreate'
      responses:
        '201':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/RuleRead'
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: No such space or record
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '409':
          description: Conflicts with what is stored
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
  /v1/spaces/{space}/hypotheses/{rule_id}:
    get:
      tags:
      - hypotheses
      summary: Get Rule
      operationId: getHypothesis
      security:
      - HTTPBearer: []
      parameters:
      - name: space
        in: path
        required: true
        schema:
          type: string
          title: Space
      - name: rule_id
        in: path
        required: true
        schema:
          type: string
          title: Rule Id
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/RuleRead'
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: No such space or record
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
    patch:
      tags:
      - hypotheses
      summary: Update Rule
      description: 'Change fields, or move the rule: a hypothesis to `promoted` becomes a principle, a

        principle to `testing` goes back to working memory, `retired` stops serving it.'
      operationId: updateHypothesis
      security:
      - HTTPBearer: []
      parameters:
      - name: space
        in: path
        required: true
        schema:
          type: string
          title: Space
      - name: rule_id
        in: path
        required: true
        schema:
          type: string
          title: Rule Id
      - name: if-match
        in: header
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          description: An ETag from a GET; 412 when stale
          title: If-Match
        description: An ETag from a GET; 412 when stale
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/RuleUpdate'
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/RuleRead'
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: No such space or record
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '409':
          description: Conflicts with what is stored
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '412':
          description: If-Match names an old version
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
    delete:
      tags:
      - hypotheses
      summary: Delete Rule
      operationId: deleteHypothesis
      security:
      - HTTPBearer: []
      parameters:
      - name: space
        in: path
        required: true
        schema:
          type: string
          title: Space
      - name: rule_id
        in: path
        required: true
        schema:
          type: string
          title: Rule Id
      - name: if-match
        in: header
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          description: An ETag from a GET; 412 when stale
          title: If-Match
        description: An ETag from a GET; 412 when stale
      responses:
        '204':
          description: Successful Response
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: No such space or record
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '412':
          description: If-Match names an old version
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
  /v1/spaces/{space}/hypotheses/{rule_id}/history:
    get:
      tags:
      - hypotheses
      summary: Rule History
      description: Who changed what and when, with the rule before and after; kept after deletion.
      operationId: getHypothesisHistory
      security:
      - HTTPBearer: []
      parameters:
      - name: space
        in: path
        required: true
        schema:
          type: string
          title: Space
      - name: rule_id
        in: path
        required: true
        schema:
          type: string
          title: Rule Id
      - name: cursor
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            maxLength: 512
          - type: 'null'
          description: next_cursor of the previous page
          title: Cursor
        description: next_cursor of the previous page
      - name: limit
        in: query
        required: false
        schema:
          type: integer
          maximum: 500
          minimum: 1
          default: 100
          title: Limit
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Page_RuleChangeRead_'
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: No such space or record
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
  /v1/spaces/{space}/principles:
    get:
      tags:
      - principles
      summary: List Rules
      description: 'Rules in the order `sort` names, across pages: oldest first, or by confidence, support,

        contradictions or last change, largest first. A cursor resumes the order it came from.'
      operationId: listPrinciples
      security:
      - HTTPBearer: []
      parameters:
      - name: space
        in: path
        required: true
        schema:
          type: string
          title: Space
      - name: status
        in: query
        required: false
        schema:
          anyOf:
          - enum:
            - active
            - retired
            type: string
          - type: 'null'
          title: Status
      - name: action_type
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            maxLength: 100
          - type: 'null'
          title: Action Type
      - name: cursor
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            maxLength: 512
          - type: 'null'
          description: next_cursor of the previous page
          title: Cursor
        description: next_cursor of the previous page
      - name: limit
        in: query
        required: false
        schema:
          type: integer
          maximum: 500
          minimum: 1
          default: 100
          title: Limit
      - name: sort
        in: query
        required: false
        schema:
          enum:
          - created
          - confidence
          - support
          - contradict
          - updated
          type: string
          default: created
          title: Sort
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Page_RuleRead_'
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: No such space or record
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
    post:
      tags:
      - principles
      summary: Create Rule
      operationId: createPrinciple
      security:
      - HTTPBearer: []
      parameters:
      - name: space
        in: path
        required: true
        schema:
          type: string
          title: Space
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/RuleCreate'
      responses:
        '201':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/RuleRead'
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: No such space or record
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '409':
          description: Conflicts with what is stored
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
  /v1/spaces/{space}/principles/{rule_id}:
    get:
      tags:
      - principles
      summary: Get Rule
      operationId: getPrinciple
      security:
      - HTTPBearer: []
      parameters:
      - name: space
        in: path
        required: true
        schema:
          type: string
          title: Space
      - name: rule_id
        in: path
        required: true
        schema:
          type: string
          title: Rule Id
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/RuleRead'
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: No such space or record
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
    patch:
      tags:
      - principles
      summary: Update Rule
      description: 'Change fields, or move the rule: a hypothesis to `promoted` becomes a principle, a

        principle to `testing` goes back to working memory, `retired` stops serving it.'
      operationId: updatePrinciple
      security:
      - HTTPBearer: []
      parameters:
      - name: space
        in: path
        required: true
        schema:
          type: string
          title: Space
      - name: rule_id
        in: path
        required: true
        schema:
          type: string
          title: Rule Id
      - name: if-match
        in: header
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          description: An ETag from a GET; 412 when stale
          title: If-Match
        description: An ETag from a GET; 412 when stale
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/RuleUpdate'
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/RuleRead'
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: No such space or record
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '409':
          description: Conflicts with what is stored
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '412':
          description: If-Match names an old version
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
    delete:
      tags:
      - principles
      summary: Delete Rule
      operationId: deletePrinciple
      security:
      - HTTPBearer: []
      parameters:
      - name: space
        in: path
        required: true
        schema:
          type: string
          title: Space
      - name: rule_id
        in: path
        required: true
        schema:
          type: string
          title: Rule Id
      - name: if-match
        in: header
        required: false
        schema:
          anyOf:
          - type: string
          - type: 'null'
          description: An ETag from a GET; 412 when stale
          title: If-Match
        description: An ETag from a GET; 412 when stale
      responses:
        '204':
          description: Successful Response
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: No such space or record
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '412':
          description: If-Match names an old version
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
  /v1/spaces/{space}/principles/{rule_id}/history:
    get:
      tags:
      - principles
      summary: Rule History
      description: Who changed what and when, with the rule before and after; kept after deletion.
      operationId: getPrincipleHistory
      security:
      - HTTPBearer: []
      parameters:
      - name: space
        in: path
        required: true
        schema:
          type: string
          title: Space
      - name: rule_id
        in: path
        required: true
        schema:
          type: string
          title: Rule Id
      - name: cursor
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            maxLength: 512
          - type: 'null'
          description: next_cursor of the previous page
          title: Cursor
        description: next_cursor of the previous page
      - name: limit
        in: query
        required: false
        schema:
          type: integer
          maximum: 500
          minimum: 1
          default: 100
          title: Limit
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Page_RuleChangeRead_'
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: No such space or record
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
  /v1/spaces/{space}/export:
    get:
      tags:
      - transfer
      summary: Export Rules
      description: Every principle and every testing or refuted hypothesis, as import takes them.
      operationId: exportRules
      security:
      - HTTPBearer: []
      parameters:
      - name: space
        in: path
        required: true
        schema:
          type: string
          title: Space
      - name: full
        in: query
        required: false
        schema:
          type: boolean
          description: 'Also ids, sources and history: a backup'
          default: false
          title: Full
        description: 'Also ids, sources and history: a backup'
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Transfer'
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: No such space or record
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
  /v1/spaces/{space}/import:
    post:
      tags:
      - transfer
      summary: Import Rules
      description: 'Add rules in bulk; rules the space already has (same type, actions, predicate) are

        skipped, so importing the same file twice adds nothing.'
      operationId: importRules
      security:
      - HTTPBearer: []
      parameters:
      - name: space
        in: path
        required: true
        schema:
          type: string
          title: Space
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/Transfer'
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ImportResult'
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: No such space or record
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '413':
          description: Body larger than the configured limit
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
  /v1/keys:
    post:
      tags:
      - keys
      summary: Create Key
      description: A new key; the secret is in this answer only and is stored hashed.
      operationId: createKey
      security:
      - HTTPBearer: []
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/KeyCreate'
      responses:
        '201':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/KeyCreated'
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
    get:
      tags:
      - keys
      summary: List Keys
      operationId: listKeys
      security:
      - HTTPBearer: []
      parameters:
      - name: cursor
        in: query
        required: false
        schema:
          anyOf:
          - type: string
            maxLength: 512
          - type: 'null'
          description: next_cursor of the previous page
          title: Cursor
        description: next_cursor of the previous page
      - name: limit
        in: query
        required: false
        schema:
          type: integer
          maximum: 500
          minimum: 1
          default: 100
          title: Limit
      responses:
        '200':
          description: Successful Response
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Page_KeyRead_'
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
  /v1/keys/{key_id}:
    delete:
      tags:
      - keys
      summary: Revoke Key
      operationId: revokeKey
      security:
      - HTTPBearer: []
      parameters:
      - name: key_id
        in: path
        required: true
        schema:
          type: string
          title: Key Id
      responses:
        '204':
          description: Successful Response
        '401':
          description: No key, or an unknown or revoked one
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: The request is invalid; detail says where
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '429':
          description: The key, or an address that failed to authenticate, is over its rate; see Retry-After
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '403':
          description: The key's role or spaces do not allow this
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: No such space or record
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '409':
          description: Conflicts with what is stored
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
components:
  schemas:
    Action:
      properties:
        type:
          type: string
          maxLength: 100
          minLength: 1
          title: Type
          examples:
          - insert
        args:
          additionalProperties: true
          type: object
          title: Args
          description: A JSON object of at most 256 keys and items in all, 4 levels deep, strings up to
            2000 characters
        text:
          type: string
          maxLength: 2000
          title: Text
          default: ''
      additionalProperties: false
      type: object
      required:
      - type
      title: Action
    Arm:
      properties:
        label:
          type: string
          maxLength: 200
          title: Label
          default: ''
        when:
          additionalProperties: true
          type: object
          title: When
          description: '{"all": [P]}, {"any": [P]}, {"not": P} or {"key": K, "op": OP, "value": V}; OP
            one of eq ne in not_in lt le gt ge contains empty nonempty exists; {} matches all'
          examples:
          - key: target_blocked_by_colors
            op: nonempty
        expect:
          type: string
          enum:
          - failure
          - success
          title: Expect
      additionalProperties: false
      type: object
      required:
      - expect
      title: Arm
      description: One side of a COMPARE rule.
    ChangeRecord:
      properties:
        rule_id:
          type: string
          maxLength: 32
          minLength: 1
          title: Rule Id
        change:
          type: string
          maxLength: 32
          minLength: 1
          title: Change
        key_id:
          anyOf:
          - type: string
            maxLength: 32
          - type: 'null'
          title: Key Id
        before:
          anyOf:
          - additionalProperties: true
            type: object
            description: A JSON object at most 64 levels deep
          - type: 'null'
          title: Before
        after:
          anyOf:
          - additionalProperties: true
            type: object
            description: A JSON object at most 64 levels deep
          - type: 'null'
          title: After
        at:
          type: string
          format: date-time
          title: At
      additionalProperties: false
      type: object
      required:
      - rule_id
      - change
      - at
      title: ChangeRecord
    ConsolidationReportRead:
      properties:
        id:
          type: integer
          title: Id
        trigger:
          type: string
          title: Trigger
        episode:
          type: integer
          title: Episode
        clusters:
          type: integer
          title: Clusters
        drafted:
          type: integer
          title: Drafted
        promoted:
          type: integer
          title: Promoted
        refuted:
          type: integer
          title: Refuted
        demoted:
          type: integer
          title: Demoted
        folded:
          type: integer
          title: Folded
        collected:
          type: integer
          title: Collected
        duration_ms:
          type: number
          title: Duration Ms
        details:
          additionalProperties: true
          type: object
          title: Details
        started_at:
          type: string
          format: date-time
          title: Started At
      type: object
      required:
      - id
      - trigger
      - episode
      - clusters
      - drafted
      - promoted
      - refuted
      - demoted
      - folded
      - collected
      - duration_ms
      - details
      - started_at
      title: ConsolidationReportRead
    ContextRead:
      properties:
        principles:
          items:
            $ref: '#/components/schemas/ServedRule'
          type: array
          title: Principles
        hypotheses:
          items:
            $ref: '#/components/schemas/ServedRule'
          type: array
          title: Hypotheses
        probes:
          items:
            $ref: '#/components/schemas/Probe'
          type: array
          title: Probes
          description: Usually empty; at most a small share of reads
        prompt_block:
          type: string
          title: Prompt Block
        token_estimate:
          type: integer
          title: Token Estimate
      type: object
      required:
      - principles
      - hypotheses
      - prompt_block
      - token_estimate
      title: ContextRead
    EpisodeEnd:
      properties:
        success:
          type: boolean
          title: Success
        score:
          anyOf:
          - type: number
          - type: 'null'
          title: Score
      additionalProperties: false
      type: object
      required:
      - success
      title: EpisodeEnd
    EpisodeEndResult:
      properties:
        episode:
          type: string
          title: Episode
        number:
          type: integer
          title: Number
          description: Place of this episode on the space's episode clock
        experiences:
          type: integer
          title: Experiences
        mean_rho:
          anyOf:
          - type: number
          - type: 'null'
          title: Mean Rho
        decayed:
          type: integer
          title: Decayed
        retired:
          type: integer
          title: Retired
        collected:
          type: integer
          title: Collected
        consolidation_due:
          type: boolean
          title: Consolidation Due
      type: object
      required:
      - episode
      - number
      - experiences
      - mean_rho
      - decayed
      - retired
      - collected
      - consolidation_due
      title: EpisodeEndResult
    EpisodeResonance:
      properties:
        episode:
          type: string
          title: Episode
        number:
          type: integer
          title: Number
        success:
          type: boolean
          title: Success
        experiences:
          type: integer
          title: Experiences
        mean_rho:
          anyOf:
          - type: number
          - type: 'null'
          title: Mean Rho
      type: object
      required:
      - episode
      - number
      - success
      - experiences
      - mean_rho
      title: EpisodeResonance
    ErrorBody:
      properties:
        detail:
          anyOf:
          - type: string
          - items:
              additionalProperties: true
              type: object
            type: array
          title: Detail
      type: object
      required:
      - detail
      title: ErrorBody
    ExperienceBatch:
      properties:
        experiences:
          items:
            $ref: '#/components/schemas/ExperienceCreate'
          type: array
          minItems: 1
          title: Experiences
      additionalProperties: false
      type: object
      required:
      - experiences
      title: ExperienceBatch
    ExperienceCreate:
      properties:
        client_id:
          anyOf:
          - type: string
            maxLength: 200
            minLength: 1
            pattern: ^[\x21-\x7e]+$
            examples:
            - robot7-ep12-s3
          - type: 'null'
          title: Client Id
          description: Makes the write idempotent within the space
        episode:
          type: string
          maxLength: 100
          minLength: 1
          title: Episode
          examples:
          - '12'
        step:
          type: integer
          exclusiveMaximum: 2147483648.0
          minimum: 0.0
          title: Step
          default: 0
        action:
          $ref: '#/components/schemas/Action'
        outcome:
          $ref: '#/components/schemas/Outcome'
        context:
          additionalProperties: true
          type: object
          title: Context
          description: A JSON object of at most 256 keys and items in all, 4 levels deep, strings up to
            2000 characters
        symbolic_state:
          additionalProperties: true
          type: object
          title: Symbolic State
          description: A JSON object of at most 256 keys and items in all, 4 levels deep, strings up to
            2000 characters
        observation:
          $ref: '#/components/schemas/Observation'
        applied_principles:
          items:
            type: string
            maxLength: 32
          type: array
          maxItems: 100
          title: Applied Principles
        applied_hypotheses:
          items:
            type: string
            maxLength: 32
          type: array
          maxItems: 100
          title: Applied Hypotheses
        caused_by:
          items:
            type: string
            maxLength: 200
            minLength: 1
            pattern: ^[\x21-\x7e]+$
            examples:
            - robot7-ep12-s3
          type: array
          maxItems: 50
          title: Caused By
          description: client_ids of earlier experiences of this episode (stored, or earlier in the same
            request) whose action this outcome is blamed on
        undoes:
          items:
            type: string
            maxLength: 200
            minLength: 1
            pattern: ^[\x21-\x7e]+$
            examples:
            - robot7-ep12-s3
          type: array
          maxItems: 50
          title: Undoes
          description: 'client_ids of earlier experiences of this episode whose effect this one reverses
            (taking out what was put in): their eventual outcome is a failure'
        probe_of:
          anyOf:
          - type: string
            maxLength: 32
            minLength: 1
          - type: 'null'
          title: Probe Of
          description: The rule whose probe this experience took (GET .../context answers them)
      additionalProperties: false
      type: object
      required:
      - episode
      - action
      - outcome
      title: ExperienceCreate
    ExperienceRead:
      properties:
        id:
          type: integer
          title: Id
        client_id:
          anyOf:
          - type: string
          - type: 'null'
          title: Client Id
        episode:
          type: string
          title: Episode
        step:
          type: integer
          title: Step
        action:
          additionalProperties: true
          type: object
          title: Action
        outcome:
          additionalProperties: true
          type: object
          title: Outcome
        context:
          additionalProperties: true
          type: object
          title: Context
        symbolic_state:
          additionalProperties: true
          type: object
          title: Symbolic State
        observation:
          additionalProperties: true
          type: object
          title: Observation
        applied_principles:
          items:
            type: string
          type: array
          title: Applied Principles
        applied_hypotheses:
          items:
            type: string
          type: array
          title: Applied Hypotheses
        caused_by:
          items:
            type: integer
          type: array
          title: Caused By
          description: ids of the experiences this one is blamed on
        undoes:
          items:
            type: integer
          type: array
          title: Undoes
          description: ids of the experiences whose effect this reverses
        consequences:
          items:
            type: integer
          type: array
          title: Consequences
          description: ids of the experiences that blame this one or reverse it
        eventual_success:
          type: boolean
          title: Eventual Success
          description: False once it, or an experience it caused (down a chain), failed
        probe_of:
          anyOf:
          - type: string
          - type: 'null'
          title: Probe Of
        rho:
          type: number
          title: Rho
        surprise:
          type: boolean
          title: Surprise
        folded:
          type: boolean
          title: Folded
        folded_into:
          anyOf:
          - type: string
          - type: 'null'
          title: Folded Into
        created_at:
          type: string
          format: date-time
          title: Created At
      type: object
      required:
      - id
      - client_id
      - episode
      - step
      - action
      - outcome
      - context
      - symbolic_state
      - observation
      - applied_principles
      - applied_hypotheses
      - caused_by
      - undoes
      - consequences
      - eventual_success
      - probe_of
      - rho
      - surprise
      - folded
      - folded_into
      - created_at
      title: ExperienceRead
    Hindsight:
      properties:
        blame_key:
          type: string
          maxLength: 100
          minLength: 1
          title: Blame Key
          examples:
          - target_blocked_by_colors
        object_key:
          type: string
          maxLength: 100
          minLength: 1
          title: Object Key
          examples:
          - color
      additionalProperties: false
      type: object
      required:
      - blame_key
      - object_key
      title: Hindsight
      description: 'How the service links a failure to the earlier action it is blamed on (DESIGN 3b):

        a failed experience whose ``symbolic_state[blame_key]`` names objects is caused by the

        latest earlier successful experience of its episode whose ``symbolic_state[object_key]``

        (or ``action.args[object_key]``) is one of them.'
    ImportResult:
      properties:
        principles:
          type: integer
          title: Principles
        hypotheses:
          type: integer
          title: Hypotheses
        skipped:
          type: integer
          title: Skipped
          description: Items that duplicate a rule the space already has
        ids:
          items:
            type: string
          type: array
          title: Ids
      type: object
      required:
      - principles
      - hypotheses
      - skipped
      - ids
      title: ImportResult
    KeyCreate:
      properties:
        role:
          type: string
          enum:
          - robot
          - planner
          - operator
          - admin
          title: Role
        spaces:
          anyOf:
          - items:
              type: string
              pattern: ^[a-z0-9][a-z0-9._-]{0,63}$
              examples:
              - brick-insertion
            type: array
            maxItems: 1000
          - type: 'null'
          title: Spaces
          description: Spaces the key may touch; null means all
        name:
          type: string
          maxLength: 200
          title: Name
          default: ''
      additionalProperties: false
      type: object
      required:
      - role
      title: KeyCreate
    KeyCreated:
      properties:
        id:
          type: string
          title: Id
        prefix:
          type: string
          title: Prefix
        name:
          type: string
          title: Name
        role:
          type: string
          enum:
          - robot
          - planner
          - operator
          - admin
          title: Role
        spaces:
          anyOf:
          - items:
              type: string
            type: array
          - type: 'null'
          title: Spaces
        created_by:
          anyOf:
          - type: string
          - type: 'null'
          title: Created By
        created_at:
          type: string
          format: date-time
          title: Created At
        key:
          type: string
          title: Key
          description: The secret; shown once, never again
      type: object
      required:
      - id
      - prefix
      - name
      - role
      - spaces
      - created_by
      - created_at
      - key
      title: KeyCreated
    KeyRead:
      properties:
        id:
          type: string
          title: Id
        prefix:
          type: string
          title: Prefix
        name:
          type: string
          title: Name
        role:
          type: string
          enum:
          - robot
          - planner
          - operator
          - admin
          title: Role
        spaces:
          anyOf:
          - items:
              type: string
            type: array
          - type: 'null'
          title: Spaces
        created_by:
          anyOf:
          - type: string
          - type: 'null'
          title: Created By
        created_at:
          type: string
          format: date-time
          title: Created At
      type: object
      required:
      - id
      - prefix
      - name
      - role
      - spaces
      - created_by
      - created_at
      title: KeyRead
    Keyframe:
      properties:
        role:
          type: string
          maxLength: 50
          minLength: 1
          title: Role
          default: frame
          examples:
          - before
        data:
          anyOf:
          - type: string
            maxLength: 4194304
          - type: 'null'
          title: Data
          description: base64
        media_type:
          anyOf:
          - type: string
            enum:
            - image/png
            - image/jpeg
            - image/webp
          - type: 'null'
          title: Media Type
        uri:
          anyOf:
          - type: string
            maxLength: 2000
            pattern: ^(https?|file|s3|gs)://\S+$
          - type: 'null'
          title: Uri
      additionalProperties: false
      type: object
      title: Keyframe
      description: 'One image of the step: inline (base64, stored by the service) or a URI it keeps.'
    Observation:
      properties:
        keyframes:
          items:
            $ref: '#/components/schemas/Keyframe'
          type: array
          maxItems: 8
          title: Keyframes
      additionalProperties: true
      type: object
      title: Observation
      description: 'What the robot saw: ``keyframes`` plus any other bounded JSON fields.'
    OpenAIReflection:
      properties:
        base_url:
          type: string
          maxLength: 2083
          minLength: 1
          format: uri
          title: Base Url
          description: Ends before /chat/completions, e.g. http://host/v1; must be on the service's PHYSMEM_REFLECTION_BASE_URLS
        model:
          type: string
          maxLength: 200
          minLength: 1
          title: Model
        api_key_env:
          anyOf:
          - type: string
            pattern: ^[A-Za-z_][A-Za-z0-9_]{0,127}$
          - type: 'null'
          title: Api Key Env
          description: Env var with the key; its name must start with PHYSMEM_LLM_
        timeout_seconds:
          type: number
          maximum: 600.0
          exclusiveMinimum: 0.0
          title: Timeout Seconds
          default: 60.0
        max_retries:
          type: integer
          maximum: 10.0
          minimum: 0.0
          title: Max Retries
          default: 2
        backoff_seconds:
          type: number
          maximum: 60.0
          minimum: 0.0
          title: Backoff Seconds
          default: 0.5
        max_concurrency:
          type: integer
          maximum: 64.0
          minimum: 1.0
          title: Max Concurrency
          default: 2
        max_tokens:
          type: integer
          maximum: 32000.0
          minimum: 64.0
          title: Max Tokens
          default: 1200
        temperature:
          type: number
          maximum: 2.0
          minimum: 0.0
          title: Temperature
          default: 0.0
        json_mode:
          type: boolean
          title: Json Mode
          description: Send response_format json_object
          default: true
        vision:
          type: boolean
          title: Vision
          description: Attach keyframes as image parts
          default: false
        max_images_per_cycle:
          type: integer
          maximum: 64.0
          minimum: 0.0
          title: Max Images Per Cycle
          default: 8
        samples_per_cluster:
          type: integer
          maximum: 5.0
          minimum: 3.0
          title: Samples Per Cluster
          default: 4
        max_clusters_per_cycle:
          type: integer
          maximum: 100.0
          minimum: 1.0
          title: Max Clusters Per Cycle
          default: 8
        fallback:
          type: string
          enum:
          - induction
          - none
          title: Fallback
          description: What drafts when the endpoint cannot be reached
          default: induction
      additionalProperties: false
      type: object
      required:
      - base_url
      - model
      title: OpenAIReflection
      description: 'An OpenAI-compatible chat-completions endpoint for the ``openai`` drafter.


        The key is never stored: ``api_key_env`` names an environment variable of the service

        that holds it (unset for local servers that need none).'
    Outcome:
      properties:
        success:
          type: boolean
          title: Success
        reward:
          anyOf:
          - type: number
          - type: 'null'
          title: Reward
        fail_tag:
          anyOf:
          - type: string
            maxLength: 100
          - type: 'null'
          title: Fail Tag
        error_code:
          anyOf:
          - type: integer
            exclusiveMaximum: 2147483648.0
            minimum: -2147483648.0
          - type: 'null'
          title: Error Code
      additionalProperties: false
      type: object
      required:
      - success
      title: Outcome
    Page_ExperienceRead_:
      properties:
        items:
          items:
            $ref: '#/components/schemas/ExperienceRead'
          type: array
          title: Items
        next_cursor:
          anyOf:
          - type: string
          - type: 'null'
          title: Next Cursor
          description: Pass as `cursor` for the next page; null at end
      type: object
      required:
      - items
      - next_cursor
      title: Page[ExperienceRead]
    Page_KeyRead_:
      properties:
        items:
          items:
            $ref: '#/components/schemas/KeyRead'
          type: array
          title: Items
        next_cursor:
          anyOf:
          - type: string
          - type: 'null'
          title: Next Cursor
          description: Pass as `cursor` for the next page; null at end
      type: object
      required:
      - items
      - next_cursor
      title: Page[KeyRead]
    Page_RuleChangeRead_:
      properties:
        items:
          items:
            $ref: '#/components/schemas/RuleChangeRead'
          type: array
          title: Items
        next_cursor:
          anyOf:
          - type: string
          - type: 'null'
          title: Next Cursor
          description: Pass as `cursor` for the next page; null at end
      type: object
      required:
      - items
      - next_cursor
      title: Page[RuleChangeRead]
    Page_RuleRead_:
      properties:
        items:
          items:
            $ref: '#/components/schemas/RuleRead'
          type: array
          title: Items
        next_cursor:
          anyOf:
          - type: string
          - type: 'null'
          title: Next Cursor
          description: Pass as `cursor` for the next page; null at end
      type: object
      required:
      - items
      - next_cursor
      title: Page[RuleRead]
    Page_SpaceRead_:
      properties:
        items:
          items:
            $ref: '#/components/schemas/SpaceRead'
          type: array
          title: Items
        next_cursor:
          anyOf:
          - type: string
          - type: 'null'
          title: Next Cursor
          description: Pass as `cursor` for the next page; null at end
      type: object
      required:
      - items
      - next_cursor
      title: Page[SpaceRead]
    Probe:
      properties:
        rule_id:
          type: string
          title: Rule Id
        action_type:
          type: string
          title: Action Type
        statement:
          type: string
          title: Statement
        reason:
          type: string
          title: Reason
      type: object
      required:
      - rule_id
      - action_type
      - statement
      - reason
      title: Probe
      description: 'A principle to test once on purpose: take ``action_type`` here although it says

        otherwise, and report the experience with ``probe_of``.'
    RecordBatchResult:
      properties:
        items:
          items:
            $ref: '#/components/schemas/RecordResult'
          type: array
          title: Items
      type: object
      required:
      - items
      title: RecordBatchResult
    RecordResult:
      properties:
        id:
          type: integer
          title: Id
        client_id:
          anyOf:
          - type: string
          - type: 'null'
          title: Client Id
        rho:
          type: number
          title: Rho
          description: Share of the active rules the outcome agreed with
        surprise:
          type: boolean
          title: Surprise
          description: 'rho < 1: nothing active anticipated this outcome'
        active_rules:
          items:
            type: string
          type: array
          title: Active Rules
        demoted:
          items:
            type: string
          type: array
          title: Demoted
          description: Principles this experience demoted to working memory as it was recorded (enough
            of their last matching experiences contradict them)
      type: object
      required:
      - id
      - client_id
      - rho
      - surprise
      - active_rules
      title: RecordResult
    ReflectionUsage:
      properties:
        cycles:
          type: integer
          title: Cycles
        requests:
          type: integer
          title: Requests
        prompt_tokens:
          type: integer
          title: Prompt Tokens
        completion_tokens:
          type: integer
          title: Completion Tokens
        images:
          type: integer
          title: Images
        seconds:
          type: number
          title: Seconds
        rejected:
          additionalProperties:
            type: integer
          type: object
          title: Rejected
        failed:
          additionalProperties:
            type: integer
          type: object
          title: Failed
        fallbacks:
          type: integer
          title: Fallbacks
      type: object
      required:
      - cycles
      - requests
      - prompt_tokens
      - completion_tokens
      - images
      - seconds
      - rejected
      - failed
      - fallbacks
      title: ReflectionUsage
      description: 'What the reflection model spent over the cycles listed in ``reports`` (each report''s

        ``details.llm`` has the figures of its own cycle).'
    RuleChangeRead:
      properties:
        id:
          type: integer
          title: Id
        rule_id:
          type: string
          title: Rule Id
        change:
          type: string
          title: Change
        key_id:
          anyOf:
          - type: string
          - type: 'null'
          title: Key Id
        before:
          anyOf:
          - additionalProperties: true
            type: object
          - type: 'null'
          title: Before
        after:
          anyOf:
          - additionalProperties: true
            type: object
          - type: 'null'
          title: After
        at:
          type: string
          format: date-time
          title: At
        imported:
          type: boolean
          title: Imported
          description: 'Came in with an import: key_id and at are what the file said, not a change made
            in this service'
          default: false
      type: object
      required:
      - id
      - rule_id
      - change
      - key_id
      - before
      - after
      - at
      title: RuleChangeRead
    RuleCreate:
      properties:
        type:
          type: string
          enum:
          - AVOID
          - PREFER
          - SEQUENCE
          - COMPARE
          - GENERAL
          title: Type
        statement:
          type: string
          maxLength: 2000
          minLength: 1
          title: Statement
        trigger_conditions:
          type: string
          maxLength: 2000
          title: Trigger Conditions
          default: ''
        evidence:
          type: string
          maxLength: 4000
          title: Evidence
          default: ''
        actions:
          items:
            type: string
            maxLength: 100
            minLength: 1
          type: array
          maxItems: 50
          title: Actions
        when:
          additionalProperties: true
          type: object
          title: When
          description: '{"all": [P]}, {"any": [P]}, {"not": P} or {"key": K, "op": OP, "value": V}; OP
            one of eq ne in not_in lt le gt ge contains empty nonempty exists; {} matches all'
          examples:
          - key: target_blocked_by_colors
            op: nonempty
        expect:
          anyOf:
          - type: string
            enum:
            - failure
            - success
          - type: 'null'
          title: Expect
          description: Implied by AVOID, PREFER, SEQUENCE
        arms:
          items:
            $ref: '#/components/schemas/Arm'
          type: array
          maxItems: 2
          title: Arms
        confidence:
          anyOf:
          - type: number
            maximum: 1.0
            minimum: 0.0
          - type: 'null'
          title: Confidence
        importance:
          type: number
          maximum: 1.0
          exclusiveMinimum: 0.0
          title: Importance
          default: 1.0
        pinned:
          type: boolean
          title: Pinned
          default: false
        support:
          type: integer
          exclusiveMaximum: 2147483648.0
          minimum: 0.0
          title: Support
          default: 0
        contradict:
          type: integer
          exclusiveMaximum: 2147483648.0
          minimum: 0.0
          title: Contradict
          default: 0
        status:
          anyOf:
          - type: string
            enum:
            - testing
            - refuted
            - active
            - retired
          - type: 'null'
          title: Status
      additionalProperties: false
      type: object
      required:
      - type
      - statement
      title: RuleCreate
    RuleRead:
      properties:
        id:
          type: string
          title: Id
        tier:
          type: string
          enum:
          - hypothesis
          - principle
          title: Tier
        type:
          type: string
          enum:
          - AVOID
          - PREFER
          - SEQUENCE
          - COMPARE
          - GENERAL
          title: Type
        statement:
          type: string
          title: Statement
        trigger_conditions:
          type: string
          title: Trigger Conditions
        evidence:
          type: string
          title: Evidence
        actions:
          items:
            type: string
          type: array
          title: Actions
        when:
          additionalProperties: true
          type: object
          title: When
        expect:
          anyOf:
          - type: string
            enum:
            - failure
            - success
          - type: 'null'
          title: Expect
        arms:
          items:
            additionalProperties: true
            type: object
          type: array
          title: Arms
        confidence:
          type: number
          title: Confidence
        confidence_tier:
          type: string
          enum:
          - HIGH
          - MEDIUM
          - LOW
          title: Confidence Tier
        importance:
          type: number
          title: Importance
        status:
          type: string
          title: Status
        pinned:
          type: boolean
          title: Pinned
        support:
          type: integer
          title: Support
        contradict:
          type: integer
          title: Contradict
        accuracy:
          anyOf:
          - type: number
          - type: 'null'
          title: Accuracy
        recent_resonance:
          anyOf:
          - type: number
          - type: 'null'
          title: Recent Resonance
          description: Consistent share of recent matches
        reinforcements:
          type: integer
          title: Reinforcements
          description: Experiences it anticipated exactly (rho = 1)
        evidence_ids:
          items:
            type: integer
          type: array
          title: Evidence Ids
        source:
          type: string
          title: Source
        version:
          type: integer
          title: Version
        created_at:
          type: string
          format: date-time
          title: Created At
        updated_at:
          type: string
          format: date-time
          title: Updated At
        probe_due:
          anyOf:
          - type: string
          - type: 'null'
          title: Probe Due
          description: 'In listings: why the next context read this principle applies to would offer it
            as a probe (a targeted test), or null'
      type: object
      required:
      - id
      - tier
      - type
      - statement
      - trigger_conditions
      - evidence
      - actions
      - when
      - expect
      - arms
      - confidence
      - confidence_tier
      - importance
      - status
      - pinned
      - support
      - contradict
      - accuracy
      - recent_resonance
      - reinforcements
      - evidence_ids
      - source
      - version
      - created_at
      - updated_at
      title: RuleRead
    RuleRecord:
      properties:
        type:
          type: string
          enum:
          - AVOID
          - PREFER
          - SEQUENCE
          - COMPARE
          - GENERAL
          title: Type
        statement:
          type: string
          maxLength: 2000
          minLength: 1
          title: Statement
        trigger_conditions:
          type: string
          maxLength: 2000
          title: Trigger Conditions
          default: ''
        evidence:
          type: string
          maxLength: 4000
          title: Evidence
          default: ''
        actions:
          items:
            type: string
            maxLength: 100
            minLength: 1
          type: array
          maxItems: 50
          title: Actions
        when:
          additionalProperties: true
          type: object
          title: When
          description: '{"all": [P]}, {"any": [P]}, {"not": P} or {"key": K, "op": OP, "value": V}; OP
            one of eq ne in not_in lt le gt ge contains empty nonempty exists; {} matches all'
          examples:
          - key: target_blocked_by_colors
            op: nonempty
        expect:
          anyOf:
          - type: string
            enum:
            - failure
            - success
          - type: 'null'
          title: Expect
          description: Implied by AVOID, PREFER, SEQUENCE
        arms:
          items:
            $ref: '#/components/schemas/Arm'
          type: array
          maxItems: 2
          title: Arms
        confidence:
          anyOf:
          - type: number
            maximum: 1.0
            minimum: 0.0
          - type: 'null'
          title: Confidence
        importance:
          type: number
          maximum: 1.0
          exclusiveMinimum: 0.0
          title: Importance
          default: 1.0
        pinned:
          type: boolean
          title: Pinned
          default: false
        support:
          type: integer
          exclusiveMaximum: 2147483648.0
          minimum: 0.0
          title: Support
          default: 0
        contradict:
          type: integer
          exclusiveMaximum: 2147483648.0
          minimum: 0.0
          title: Contradict
          default: 0
        status:
          anyOf:
          - type: string
            enum:
            - testing
            - refuted
            - active
            - retired
          - type: 'null'
          title: Status
        id:
          anyOf:
          - type: string
            maxLength: 32
            minLength: 1
            pattern: ^[A-Za-z0-9_-]+$
          - type: 'null'
          title: Id
        source:
          anyOf:
          - type: string
            maxLength: 32
            minLength: 1
          - type: 'null'
          title: Source
      additionalProperties: false
      type: object
      required:
      - type
      - statement
      title: RuleRecord
      description: A rule as ``POST .../principles`` takes it, plus, in a full backup, its id and source.
    RuleUpdate:
      properties:
        statement:
          anyOf:
          - type: string
            maxLength: 2000
            minLength: 1
          - type: 'null'
          title: Statement
        trigger_conditions:
          anyOf:
          - type: string
            maxLength: 2000
          - type: 'null'
          title: Trigger Conditions
        evidence:
          anyOf:
          - type: string
            maxLength: 4000
          - type: 'null'
          title: Evidence
        actions:
          anyOf:
          - items:
              type: string
              maxLength: 100
              minLength: 1
            type: array
            maxItems: 50
          - type: 'null'
          title: Actions
        when:
          anyOf:
          - additionalProperties: true
            type: object
            description: '{"all": [P]}, {"any": [P]}, {"not": P} or {"key": K, "op": OP, "value": V};
              OP one of eq ne in not_in lt le gt ge contains empty nonempty exists; {} matches all'
            examples:
            - key: target_blocked_by_colors
              op: nonempty
          - type: 'null'
          title: When
        confidence:
          anyOf:
          - type: number
            maximum: 1.0
            minimum: 0.0
          - type: 'null'
          title: Confidence
        importance:
          anyOf:
          - type: number
            maximum: 1.0
            exclusiveMinimum: 0.0
          - type: 'null'
          title: Importance
        pinned:
          anyOf:
          - type: boolean
          - type: 'null'
          title: Pinned
        status:
          anyOf:
          - type: string
            enum:
            - testing
            - promoted
            - refuted
            - active
            - retired
          - type: 'null'
          title: Status
          description: 'Hypotheses: testing, refuted, or promoted (it becomes a principle). Principles:
            active, retired, or testing (demoted back to working memory).'
      additionalProperties: false
      type: object
      title: RuleUpdate
    ServedRule:
      properties:
        id:
          type: string
          title: Id
        tier:
          type: string
          enum:
          - hypothesis
          - principle
          title: Tier
        type:
          type: string
          title: Type
        statement:
          type: string
          title: Statement
        actions:
          items:
            type: string
          type: array
          title: Actions
        when:
          additionalProperties: true
          type: object
          title: When
        expect:
          anyOf:
          - type: string
          - type: 'null'
          title: Expect
        confidence:
          type: number
          title: Confidence
        confidence_tier:
          type: string
          enum:
          - HIGH
          - MEDIUM
          - LOW
          title: Confidence Tier
        importance:
          type: number
          title: Importance
        score:
          type: number
          title: Score
          description: relevance x confidence x importance x recent resonance
      type: object
      required:
      - id
      - tier
      - type
      - statement
      - actions
      - when
      - expect
      - confidence
      - confidence_tier
      - importance
      - score
      title: ServedRule
    SpaceConfig:
      properties:
        n_max:
          type: integer
          minimum: 10.0
          title: N Max
          default: 3000
        folded_ttl_episodes:
          type: integer
          minimum: 1.0
          title: Folded Ttl Episodes
          default: 100
        consolidation_interval_episodes:
          type: integer
          minimum: 1.0
          title: Consolidation Interval Episodes
          default: 50
        consolidation_tick_seconds:
          type: number
          exclusiveMinimum: 0.0
          title: Consolidation Tick Seconds
          default: 15.0
        cluster_min_size:
          type: integer
          minimum: 1.0
          title: Cluster Min Size
          default: 2
        cluster_similarity:
          type: number
          maximum: 1.0
          exclusiveMinimum: 0.0
          title: Cluster Similarity
          default: 0.6
        hypotheses_per_cluster:
          type: integer
          maximum: 3.0
          minimum: 1.0
          title: Hypotheses Per Cluster
          default: 2
        promote_confidence:
          type: number
          maximum: 1.0
          minimum: 0.0
          title: Promote Confidence
          default: 0.8
        promote_support:
          type: integer
          minimum: 1.0
          title: Promote Support
          default: 3
        promote_accuracy:
          type: number
          maximum: 1.0
          minimum: 0.0
          title: Promote Accuracy
          default: 0.85
        draft_accuracy:
          anyOf:
          - type: number
            maximum: 1.0
            minimum: 0.5
          - type: 'null'
          title: Draft Accuracy
          description: Purity a draft needs; default promote_accuracy
        promotion_test:
          type: string
          enum:
          - bayes
          - wilson
          title: Promotion Test
          description: 'bayes: the condition must change the outcome (promote_bayes_factor) and confidence,
            the measured reliability, clear promote_accuracy; wilson: the old gate, the paper''s confidence
            update and a Wilson bound at promote_evidence_z'
          default: bayes
        promote_bayes_factor:
          type: number
          maximum: 1000000.0
          minimum: 1.0
          title: Promote Bayes Factor
          default: 50.0
        refute_belief:
          type: number
          exclusiveMaximum: 1.0
          minimum: 0.0
          title: Refute Belief
          default: 0.05
        demote_belief:
          type: number
          exclusiveMaximum: 1.0
          minimum: 0.0
          title: Demote Belief
          default: 0.25
        reliability_memory:
          type: integer
          maximum: 100000.0
          minimum: 2.0
          title: Reliability Memory
          description: Observations a rule's reliability spans
          default: 50
        promote_evidence_z:
          type: number
          maximum: 5.0
          minimum: 0.0
          title: Promote Evidence Z
          default: 1.64
        refute_confidence:
          type: number
          maximum: 1.0
          minimum: 0.0
          title: Refute Confidence
          default: 0.3
        refute_contradictions:
          type: integer
          minimum: 1.0
          title: Refute Contradictions
          default: 2
        principles_in_prompt:
          type: integer
          maximum: 50.0
          minimum: 0.0
          title: Principles In Prompt
          default: 5
        hypotheses_in_prompt:
          type: integer
          maximum: 50.0
          minimum: 0.0
          title: Hypotheses In Prompt
          default: 3
        decay_gamma:
          type: number
          maximum: 1.0
          exclusiveMinimum: 0.0
          title: Decay Gamma
          default: 0.995
        retire_importance:
          type: number
          exclusiveMaximum: 1.0
          minimum: 0.0
          title: Retire Importance
          default: 0.2
        demote_window:
          type: integer
          minimum: 1.0
          title: Demote Window
          default: 5
        demote_contradictions:
          type: integer
          minimum: 1.0
          title: Demote Contradictions
          default: 3
        initial_confidence:
          type: number
          maximum: 1.0
          minimum: 0.0
          title: Initial Confidence
          default: 0.5
        hypothesis_ttl_episodes:
          type: integer
          minimum: 1.0
          title: Hypothesis Ttl Episodes
          default: 100
        hindsight:
          anyOf:
          - $ref: '#/components/schemas/Hindsight'
          - type: 'null'
        probes:
          type: boolean
          title: Probes
          default: true
        probe_after_episodes:
          type: integer
          minimum: 1.0
          title: Probe After Episodes
          default: 10
        probe_share:
          type: number
          maximum: 1.0
          minimum: 0.0
          title: Probe Share
          default: 0.05
        resonance:
          type: boolean
          title: Resonance
          default: true
        verification:
          type: boolean
          title: Verification
          default: true
        forgetting:
          type: boolean
          title: Forgetting
          default: true
        folding:
          type: boolean
          title: Folding
          default: true
        working_memory:
          type: boolean
          title: Working Memory
          default: true
        episodic:
          type: boolean
          title: Episodic
          default: true
        reflection:
          type: string
          enum:
          - induction
          - openai
          title: Reflection
          default: induction
        embedder:
          type: string
          enum:
          - hashing
          - minilm
          title: Embedder
          default: hashing
        openai:
          anyOf:
          - $ref: '#/components/schemas/OpenAIReflection'
          - type: 'null'
      additionalProperties: false
      type: object
      title: SpaceConfig
      description: Hyperparameters (the paper's Appendix A), mechanism switches and backends.
    SpaceConfigPatch:
      properties:
        n_max:
          anyOf:
          - type: integer
            minimum: 10.0
          - type: 'null'
          title: N Max
        folded_ttl_episodes:
          anyOf:
          - type: integer
            minimum: 1.0
          - type: 'null'
          title: Folded Ttl Episodes
        consolidation_interval_episodes:
          anyOf:
          - type: integer
            minimum: 1.0
          - type: 'null'
          title: Consolidation Interval Episodes
        consolidation_tick_seconds:
          anyOf:
          - type: number
            exclusiveMinimum: 0.0
          - type: 'null'
          title: Consolidation Tick Seconds
        cluster_min_size:
          anyOf:
          - type: integer
            minimum: 1.0
          - type: 'null'
          title: Cluster Min Size
        cluster_similarity:
          anyOf:
          - type: number
            maximum: 1.0
            exclusiveMinimum: 0.0
          - type: 'null'
          title: Cluster Similarity
        hypotheses_per_cluster:
          anyOf:
          - type: integer
            maximum: 3.0
            minimum: 1.0
          - type: 'null'
          title: Hypotheses Per Cluster
        promote_confidence:
          anyOf:
          - type: number
            maximum: 1.0
            minimum: 0.0
          - type: 'null'
          title: Promote Confidence
        promote_support:
          anyOf:
          - type: integer
            minimum: 1.0
          - type: 'null'
          title: Promote Support
        promote_accuracy:
          anyOf:
          - type: number
            maximum: 1.0
            minimum: 0.0
          - type: 'null'
          title: Promote Accuracy
        draft_accuracy:
          anyOf:
          - type: number
            maximum: 1.0
            minimum: 0.5
          - type: 'null'
          title: Draft Accuracy
        promotion_test:
          anyOf:
          - type: string
            enum:
            - bayes
            - wilson
          - type: 'null'
          title: Promotion Test
        promote_bayes_factor:
          anyOf:
          - type: number
            maximum: 1000000.0
            minimum: 1.0
          - type: 'null'
          title: Promote Bayes Factor
        refute_belief:
          anyOf:
          - type: number
            exclusiveMaximum: 1.0
            minimum: 0.0
          - type: 'null'
          title: Refute Belief
        demote_belief:
          anyOf:
          - type: number
            exclusiveMaximum: 1.0
            minimum: 0.0
          - type: 'null'
          title: Demote Belief
        reliability_memory:
          anyOf:
          - type: integer
            maximum: 100000.0
            minimum: 2.0
          - type: 'null'
          title: Reliability Memory
        promote_evidence_z:
          anyOf:
          - type: number
            maximum: 5.0
            minimum: 0.0
          - type: 'null'
          title: Promote Evidence Z
        refute_confidence:
          anyOf:
          - type: number
            maximum: 1.0
            minimum: 0.0
          - type: 'null'
          title: Refute Confidence
        refute_contradictions:
          anyOf:
          - type: integer
            minimum: 1.0
          - type: 'null'
          title: Refute Contradictions
        principles_in_prompt:
          anyOf:
          - type: integer
            maximum: 50.0
            minimum: 0.0
          - type: 'null'
          title: Principles In Prompt
        hypotheses_in_prompt:
          anyOf:
          - type: integer
            maximum: 50.0
            minimum: 0.0
          - type: 'null'
          title: Hypotheses In Prompt
        decay_gamma:
          anyOf:
          - type: number
            maximum: 1.0
            exclusiveMinimum: 0.0
          - type: 'null'
          title: Decay Gamma
        retire_importance:
          anyOf:
          - type: number
            exclusiveMaximum: 1.0
            minimum: 0.0
          - type: 'null'
          title: Retire Importance
        demote_window:
          anyOf:
          - type: integer
            minimum: 1.0
          - type: 'null'
          title: Demote Window
        demote_contradictions:
          anyOf:
          - type: integer
            minimum: 1.0
          - type: 'null'
          title: Demote Contradictions
        initial_confidence:
          anyOf:
          - type: number
            maximum: 1.0
            minimum: 0.0
          - type: 'null'
          title: Initial Confidence
        hypothesis_ttl_episodes:
          anyOf:
          - type: integer
            minimum: 1.0
          - type: 'null'
          title: Hypothesis Ttl Episodes
        hindsight:
          anyOf:
          - $ref: '#/components/schemas/Hindsight'
          - type: 'null'
        probes:
          anyOf:
          - type: boolean
          - type: 'null'
          title: Probes
        probe_after_episodes:
          anyOf:
          - type: integer
            minimum: 1.0
          - type: 'null'
          title: Probe After Episodes
        probe_share:
          anyOf:
          - type: number
            maximum: 1.0
            minimum: 0.0
          - type: 'null'
          title: Probe Share
        resonance:
          anyOf:
          - type: boolean
          - type: 'null'
          title: Resonance
        verification:
          anyOf:
          - type: boolean
          - type: 'null'
          title: Verification
        forgetting:
          anyOf:
          - type: boolean
          - type: 'null'
          title: Forgetting
        folding:
          anyOf:
          - type: boolean
          - type: 'null'
          title: Folding
        working_memory:
          anyOf:
          - type: boolean
          - type: 'null'
          title: Working Memory
        episodic:
          anyOf:
          - type: boolean
          - type: 'null'
          title: Episodic
        reflection:
          anyOf:
          - type: string
            enum:
            - induction
            - openai
          - type: 'null'
          title: Reflection
        embedder:
          anyOf:
          - type: string
            enum:
            - hashing
            - minilm
          - type: 'null'
          title: Embedder
        openai:
          anyOf:
          - $ref: '#/components/schemas/OpenAIReflection'
          - type: 'null'
      additionalProperties: false
      type: object
      title: SpaceConfigPatch
      description: Any subset of :class:`SpaceConfig`; the fields given replace the current ones.
    SpaceCreate:
      properties:
        name:
          type: string
          pattern: ^[a-z0-9][a-z0-9._-]{0,63}$
          title: Name
          examples:
          - brick-insertion
        task:
          $ref: '#/components/schemas/TaskCard'
        config:
          $ref: '#/components/schemas/SpaceConfigPatch'
      additionalProperties: false
      type: object
      required:
      - name
      - task
      title: SpaceCreate
    SpaceRead:
      properties:
        name:
          type: string
          title: Name
        task:
          $ref: '#/components/schemas/TaskCard'
        config:
          $ref: '#/components/schemas/SpaceConfig'
        episodes_ended:
          type: integer
          title: Episodes Ended
        pending_surprises:
          type: integer
          title: Pending Surprises
        version:
          type: integer
          title: Version
        created_at:
          type: string
          format: date-time
          title: Created At
        updated_at:
          type: string
          format: date-time
          title: Updated At
      type: object
      required:
      - name
      - task
      - config
      - episodes_ended
      - pending_surprises
      - version
      - created_at
      - updated_at
      title: SpaceRead
    SpaceUpdate:
      properties:
        task:
          anyOf:
          - $ref: '#/components/schemas/TaskCard'
          - type: 'null'
        config:
          anyOf:
          - $ref: '#/components/schemas/SpaceConfigPatch'
          - type: 'null'
      additionalProperties: false
      type: object
      title: SpaceUpdate
    StatsRead:
      properties:
        space:
          type: string
          title: Space
        episodes_ended:
          type: integer
          title: Episodes Ended
        pending_surprises:
          type: integer
          title: Pending Surprises
        tiers:
          $ref: '#/components/schemas/TierCounts'
        resonance:
          items:
            $ref: '#/components/schemas/EpisodeResonance'
          type: array
          title: Resonance
        reports:
          items:
            $ref: '#/components/schemas/ConsolidationReportRead'
          type: array
          title: Reports
        reflection:
          $ref: '#/components/schemas/ReflectionUsage'
      type: object
      required:
      - space
      - episodes_ended
      - pending_surprises
      - tiers
      - resonance
      - reports
      - reflection
      title: StatsRead
    TaskCard:
      properties:
        name:
          type: string
          maxLength: 200
          minLength: 1
          title: Name
        description:
          type: string
          maxLength: 4000
          title: Description
          default: ''
        actions:
          items:
            type: string
          type: array
          maxItems: 100
          title: Actions
        key_properties:
          items:
            type: string
          type: array
          maxItems: 200
          title: Key Properties
      additionalProperties: false
      type: object
      required:
      - name
      title: TaskCard
    TierCounts:
      properties:
        experiences:
          type: integer
          title: Experiences
        experiences_folded:
          type: integer
          title: Experiences Folded
        hypotheses_testing:
          type: integer
          title: Hypotheses Testing
        hypotheses_promoted:
          type: integer
          title: Hypotheses Promoted
        hypotheses_refuted:
          type: integer
          title: Hypotheses Refuted
        principles_active:
          type: integer
          title: Principles Active
        principles_retired:
          type: integer
          title: Principles Retired
        principles_pinned:
          type: integer
          title: Principles Pinned
        consequences:
          type: integer
          title: Consequences
          description: Links from an outcome to the action it blames
        consequences_inferred:
          type: integer
          title: Consequences Inferred
          description: Of those, linked by the space's hindsight
        probes_taken:
          type: integer
          title: Probes Taken
          description: Experiences reported as a probe of a rule
      type: object
      required:
      - experiences
      - experiences_folded
      - hypotheses_testing
      - hypotheses_promoted
      - hypotheses_refuted
      - principles_active
      - principles_retired
      - principles_pinned
      - consequences
      - consequences_inferred
      - probes_taken
      title: TierCounts
    Transfer:
      properties:
        space:
          anyOf:
          - type: string
          - type: 'null'
          title: Space
          description: Where an export came from
        exported_at:
          anyOf:
          - type: string
            format: date-time
          - type: 'null'
          title: Exported At
        principles:
          items:
            $ref: '#/components/schemas/RuleRecord'
          type: array
          title: Principles
        hypotheses:
          items:
            $ref: '#/components/schemas/RuleRecord'
          type: array
          title: Hypotheses
        history:
          items:
            $ref: '#/components/schemas/ChangeRecord'
          type: array
          title: History
      additionalProperties: false
      type: object
      title: Transfer
      description: 'Export''s output and import''s input. A plain export carries rules as

        ``POST .../principles`` takes them: prior knowledge for a new deployment. A full one

        (``?full=true``) also carries ids, sources and every history row: a backup.'
  securitySchemes:
    HTTPBearer:
      type: http
      description: 'An API key: `Authorization: Bearer <key>`'
      scheme: bearer
