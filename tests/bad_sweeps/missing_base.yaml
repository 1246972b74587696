base: nowhere/nothing.yaml
