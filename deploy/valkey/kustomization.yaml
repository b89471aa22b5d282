# A small Valkey for the replicas' shared cache and jobs: one pod, its data on a volume (append
# only file, so that jobs' records survive a restart of the pod), its memory bounded with the
# least recently used model results evicted first.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
labels:
  - pairs:
      app.kubernetes.io/name: tvi-valkey
      app.kubernetes.io/part-of: tvi-service
    includeSelectors: false
resources:
  - statefulset.yaml
  - service.yaml
configMapGenerator:
  - name: tvi-valkey-config
    files:
      - valkey.conf
