# On CPU: a replica computing a site keeps both its cores busy. overlays/queue-depth-autoscaling
# adds the worker-queue depth where a metrics adapter serves it (docs/operations.md).
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: tvi-service
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: tvi-service
  minReplicas: 2
  maxReplicas: 10
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 300
      policies:
        - type: Pods
          value: 1
          periodSeconds: 60
