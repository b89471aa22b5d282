# The in-cluster setup with the autoscaler also following the worker-queue depth per pod
# (tvi_worker_queue_depth): requests admitted and waiting for a worker. Needs a metrics adapter
# that serves Prometheus series as custom metrics (prometheus-adapter, with the rule in
# docs/operations.md); without one the HPA reports the metric unavailable and scales on CPU.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - ../in-cluster-valkey
patches:
  - target:
      group: autoscaling
      version: v2
      kind: HorizontalPodAutoscaler
      name: tvi-service
    patch: |-
      - op: add
        path: /spec/metrics/-
        value:
          type: Pods
          pods:
            metric:
              name: tvi_worker_queue_depth
            target:
              type: AverageValue
              averageValue: "2"
