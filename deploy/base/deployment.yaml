apiVersion: apps/v1
kind: Deployment
metadata:
  name: tvi-service
spec:
  replicas: 2
  revisionHistoryLimit: 5
  selector:
    matchLabels:
      app.kubernetes.io/component: api
      app.kubernetes.io/instance: tvi-service
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0
      maxSurge: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/component: api
        app.kubernetes.io/instance: tvi-service
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "8080"
        prometheus.io/path: /metrics
    spec:
      # Longer than --shutdown-grace-seconds (30): SIGTERM drains the requests in flight; a job
      # still unfinished then is taken over by another replica once its lease (5 s) ends.
      terminationGracePeriodSeconds: 40
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      topologySpreadConstraints:
        - maxSkew: 1
          topologyKey: kubernetes.io/hostname
          whenUnsatisfiable: ScheduleAnyway
          labelSelector:
            matchLabels:
              app.kubernetes.io/component: api
              app.kubernetes.io/instance: tvi-service
      containers:
        - name: tvi-service
          image: tvi-service
          imagePullPolicy: IfNotPresent
          args: ["serve"]
          ports:
            - name: http
              containerPort: 8080
              protocol: TCP
          env:
            - name: TVI_LISTEN
              value: "0.0.0.0:8080"
            # The shared model cache and jobs: the URL (with its password, if any) from a Secret,
            # made by the overlay (in-cluster Valkey) or by the operator (external server).
            - name: TVI_CACHE_URL
              valueFrom:
                secretKeyRef:
                  name: tvi-service-cache
                  key: url
            - name: TVI_API_KEYS_FILE
              value: /etc/tvi-service/api-keys/keys
            - name: RUST_LOG
              value: info
            # The service's byte budgets, MiB, from which the memory limit below is derived:
            # bodies being received at once (default 1024), and what jobs hold together, bodies of
            # unfinished jobs and answers of finished ones (default 256).
            - name: TVI_UPLOAD_BUFFER_MIB
              value: "192"
            - name: TVI_JOB_MEMORY_MIB
              value: "128"
          volumeMounts:
            - name: api-keys
              mountPath: /etc/tvi-service/api-keys
              readOnly: true
            # With --cache-url the image's directory store (/var/cache/tvi-service) is not
            # opened: the root file system can stay read-only.
          # Sized from BENCHMARKS.md ("Replicas"): the model runs one request on every core the
          # container has (workers follow its CPU quota), so a replica gets two whole cores.
          # Memory, the sum of the bounds: bodies being received (TVI_UPLOAD_BUFFER_MIB, 192) +
          # what jobs hold (TVI_JOB_MEMORY_MIB, 128) + the working memory of the two workers'
          # requests (the third hostile audit's largest peak of one request, a WAV or CSV body at
          # the 32 MiB body limit, was 587 MiB; two at once are bounded by the upload buffer's
          # bodies, so 2 × 300) + the in-memory model cache (128 entries of each kind, at most
          # 16 rail receptance tables of 1.2 MB: 40) + the process at rest (28 MiB after the
          # paper's Table 5 and 6 examples cold, BENCHMARKS.md): about 1 GiB; the limit leaves a
          # quarter more. The request is what a replica holds busy without jobs.
          resources:
            requests:
              cpu: "2"
              memory: 512Mi
            limits:
              cpu: "2"
              memory: 1280Mi
          readinessProbe:
            httpGet:
              path: /readyz
              port: http
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 2
          livenessProbe:
            httpGet:
              path: /healthz
              port: http
            initialDelaySeconds: 5
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          startupProbe:
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 1
            failureThreshold: 30
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
      volumes:
        - name: api-keys
          secret:
            secretName: tvi-service-api-keys
