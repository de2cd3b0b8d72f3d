// A folder that is not a pipeline stage.
