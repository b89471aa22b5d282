# A node drain leaves one replica serving; the jobs of the one that goes are taken over.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: tvi-service
spec:
  minAvailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/component: api
      app.kubernetes.io/instance: tvi-service
