apiVersion: v1
kind: Service
metadata:
  name: tvi-valkey
spec:
  selector:
    app.kubernetes.io/component: cache
    app.kubernetes.io/instance: tvi-valkey
  ports:
    - name: valkey
      port: 6379
      targetPort: valkey
      protocol: TCP
